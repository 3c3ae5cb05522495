// The adapter that makes textbook_quat.hpp a quatcheck subject, "example<float>".
// Registered by one line in CMakeLists.txt:
//   quatcheck_add_subject(make_subject_example_float SOURCES example_subject.cpp)
#include <utility>
#include <vector>

#include "examples/user_subject/textbook_quat.hpp"
#include "subjects/pack.hpp"

namespace {

using qc::Mat3, qc::Quat, qc::Vec3;  // quatcheck's value types, x y z w
using qc::subjects::entry, qc::subjects::Op;

// Conventions: quatcheck passes quaternions as x y z w; textbook stores w first.
textbook::quat in(Quat<float> q) { return {q.w, q.x, q.y, q.z}; }
textbook::vec3 in(Vec3<float> v) { return {v.x, v.y, v.z}; }
Quat<float> out(textbook::quat q) { return {q.x, q.y, q.z, q.w}; }
Vec3<float> out(textbook::vec3 v) { return {v.x, v.y, v.z}; }
Mat3<float> out(const textbook::mat3& a) {
  Mat3<float> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = a.m[r][c];  // both row-major, v' = M v
  return m;
}

// One function per supported op, in qc value types.
Quat<float> mul(Quat<float> p, Quat<float> q) { return out(in(p) * in(q)); }
Mat3<float> to_matrix(Quat<float> q) { return out(textbook::to_matrix(in(q))); }
Vec3<float> rotate(Quat<float> q, Vec3<float> v) { return out(textbook::rotate(in(q), in(v))); }

}  // namespace

qc::harness::Subject make_subject_example_float() {
  std::vector<qc::harness::Entry> entries{
      entry<Op::mul, &mul>("textbook::operator*(p, q)"),
      entry<Op::to_matrix, &to_matrix>("textbook::to_matrix(q)"),
      entry<Op::rotate, &rotate>("textbook::rotate(q, v)", {.notes = "via to_matrix: assumes a unit q"}),
  };
  // Every other op of the table is declared, with a reason: never silently missing.
  std::vector<qc::harness::Unsupported> unsupported;
  for (const auto& spec : qc::harness::op_table)
    if (spec.op != Op::mul && spec.op != Op::to_matrix && spec.op != Op::rotate)
      unsupported.push_back({spec.op, "not in the textbook library"});
  return {.library = "example",
          .precision = qc::harness::Precision::f32,
          .version = "1.0",
          .entries = std::move(entries),
          .unsupported = std::move(unsupported),
          .gating = false};
}
