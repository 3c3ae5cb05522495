// The registry and each subject's declaration: every op of the table is
// either supported or declared unsupported (never silently missing).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "compare.hpp"

namespace subjects_test {
namespace {

TEST(Registry, HasTheBuiltInSubjects) {
  for (const char* name : {"qc<float>", "qc<double>", "eigen<float>", "eigen<double>", "glm<float>", "glm<double>",
                           "naive<float>"})
    EXPECT_NE(find_subject(name), nullptr) << name;
  EXPECT_EQ(find_subject("nope<float>"), nullptr);
}

TEST(Registry, NamesAreUniqueAndFindable) {
  std::set<std::string> names;
  for (const Subject& s : all_subjects()) {
    EXPECT_TRUE(names.insert(s.name()).second) << "duplicate " << s.name();
    EXPECT_EQ(find_subject(s.name()), &s);
  }
}

TEST(Registry, VersionsAndGating) {
  for (const Subject& s : all_subjects()) {
    EXPECT_FALSE(s.version.empty()) << s.name();
    EXPECT_EQ(s.gating, s.library == "qc") << s.name() << ": only our own subjects gate";
  }
  EXPECT_EQ(find_subject("eigen<double>")->version, "3.4.0");
  EXPECT_EQ(find_subject("glm<double>")->version, "0.9.9.8");
}

TEST(Registry, EveryOpIsSupportedOrDeclaredUnsupported) {
  for (const Subject& s : all_subjects()) {
    for (const OpSpec& op : op_table) {
      int entries = 0, declared = 0;
      for (const Entry& e : s.entries) entries += e.op == op.op;
      for (const Unsupported& u : s.unsupported) {
        if (u.op != op.op) continue;
        ++declared;
        EXPECT_FALSE(u.reason.empty()) << s.name() << " " << op.name << ": unsupported without a reason";
      }
      EXPECT_TRUE((entries > 0) != (declared > 0))
          << s.name() << " " << op.name << ": " << entries << " entries, declared unsupported " << declared << " times";
      EXPECT_LE(declared, 1) << s.name() << " " << op.name;
    }
  }
}

TEST(Registry, EntriesAreWellFormed) {
  for (const Subject& s : all_subjects()) {
    std::set<std::string> ids;
    for (const Entry& e : s.entries) {
      EXPECT_TRUE(ids.insert(e.id()).second) << s.name() << ": duplicate entry " << e.id();
      EXPECT_NE(e.fn, nullptr) << s.name() << " " << e.id();
      EXPECT_FALSE(e.calls.empty()) << s.name() << " " << e.id();
      if (spec(e.op).takes_order) {
        EXPECT_NE(e.orders, 0u) << s.name() << " " << e.id() << ": supports no Euler order";
        EXPECT_EQ(e.orders & ~Entry::all_orders, 0u) << s.name() << " " << e.id();
      }
    }
  }
}

// Every subject and entry answers with the result width of its op, and
// (through whatever the library does) never crashes on the degenerate inputs
// the fuzzers will throw at it: zeros, NaN, huge values.
TEST(Registry, EntriesSurviveDegenerateInputs) {
  for (const Subject& s : all_subjects()) {
    for (const Entry& e : s.entries) {
      const OpSpec& op = spec(e.op);
      for (double x : {0.0, std::nan(""), 1e300, -1.0}) {
        Call call{e.op, {}, {}};
        for (int i = 0; i < input_width(op); ++i) call.in.push(s.precision == Precision::f32 ? double(float(x)) : x);
        for (int i = 0; i < qc::euler_order_count; ++i) {
          call.order = qc::euler_order(i);
          if (!e.supports(call.order)) continue;
          EXPECT_EQ(e.fn(call).n, width(op.result)) << s.name() << " " << e.id();
          if (!op.takes_order) break;
        }
      }
    }
  }
}

}  // namespace
}  // namespace subjects_test
