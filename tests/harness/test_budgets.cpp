#include <gtest/gtest.h>

#include "harness/budgets.hpp"

using namespace qc::harness;

namespace {
int error_line(const std::string& text) {
  try {
    parse_budgets(text, "t.txt", all_subjects());
  } catch (const BudgetError& e) {
    return e.line;
  }
  return -1;
}
}  // namespace

TEST(Budgets, ParsesAndFormatsRoundTrip) {
  const auto b = parse_budgets("# c\ncap 100\n[qc<float>]\nmul uniform 0.5\nfrom_matrix near_half_turn 1\n", "t", all_subjects());
  EXPECT_EQ(b.cap, 100);
  ASSERT_NE(b.find({"qc<float>", "mul", InputClass::uniform}), nullptr);
  EXPECT_EQ(*b.find({"qc<float>", "mul", InputClass::uniform}), 0.5);
  const auto again = parse_budgets(format_budgets(b), "t", all_subjects());
  ASSERT_EQ(again.max_ulps.size(), b.max_ulps.size());
  for (const auto& [k, v] : b.max_ulps) {
    ASSERT_NE(again.find(k), nullptr);
    EXPECT_EQ(*again.find(k), v);
  }
}

TEST(Budgets, RejectsMalformedWithLineNumbers) {
  EXPECT_EQ(error_line("cap 100\n[nope<float>]\n"), 2);                           // unknown subject
  EXPECT_EQ(error_line("cap 100\n[qc<float>]\nfrobnicate uniform 1\n"), 3);       // unknown op
  EXPECT_EQ(error_line("cap 100\n[qc<float>]\nmul sideways 1\n"), 3);             // unknown class
  EXPECT_EQ(error_line("cap 100\n[qc<float>]\nmul uniform -1\n"), 3);             // negative
  EXPECT_EQ(error_line("cap 100\n[qc<float>]\nmul uniform\n"), 3);                // missing number
  EXPECT_EQ(error_line("cap 100\n[qc<float>]\nmul uniform abc\n"), 3);            // not a number
  EXPECT_EQ(error_line("cap 100\n[qc<float>]\nmul uniform 1\nmul uniform 2\n"), 4);  // duplicate
  EXPECT_EQ(error_line("[qc<float>]\nmul uniform 1\n"), 2);                       // missing cap
  EXPECT_EQ(error_line("[qc<float>]\n"), 1);                                      // no cap at all
  EXPECT_EQ(error_line("cap 100\n[qc<float>]\nmul uniform 101\n"), 3);            // above cap
  EXPECT_EQ(error_line("cap 100\ncap 100\n"), 2);                                 // duplicate cap
  EXPECT_EQ(error_line("cap 100\nmul uniform 1\n"), 2);                           // before a section
  EXPECT_EQ(error_line("cap 100\n[qc<float>\n"), 2);                              // unterminated
}

TEST(Budgets, BudgetFromObservedRoundsUp) {
  EXPECT_EQ(budget_from_observed(0.5), 0.5);
  EXPECT_EQ(budget_from_observed(0.501), 0.51);
  EXPECT_EQ(budget_from_observed(0), 0);
}

TEST(Budgets, CommittedFileLoadsAndKeepsQcWithinTarget) {
  const auto b = load_budgets(default_budgets_path(), all_subjects());
  EXPECT_GT(b.max_ulps.size(), 100u);
  for (const auto& [k, v] : b.max_ulps) {
    const Subject* s = find_subject(k.subject);
    ASSERT_NE(s, nullptr);
    if (s->gating && !exempt_from_target(k.cls)) {
      EXPECT_LE(v, 1.0) << k.subject << " " << k.entry << " " << class_name(k.cls);
    }
  }
}
