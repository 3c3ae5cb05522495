// quatcheck_bench: every op of qc<float> and qc<double> against Eigen and GLM,
// on the same pre-generated inputs (bench/data.hpp, 4096 of each, cycling),
// plus the batch loops users run, in ONE binary and ONE run. After the run it
// prints (and with --qc_md=FILE writes, as markdown) the ratio table:
// qc time / the faster peer's time, per op and precision.
//
//   quatcheck_bench [--qc_md=reports/performance.md] [--qc_throughput]
//                   [Google Benchmark flags, e.g. --benchmark_out=build/bench/bench.json]
//
// --qc_throughput registers (only) the suite-throughput benchmarks instead:
// reference-checked samples per second (generate + entry + measure), 1 and 2
// threads (bench/throughput.cpp).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <glm/gtx/euler_angles.hpp>
#include <glm/gtx/quaternion.hpp>

#include "bench/data.hpp"
#include "qc/batch.hpp"
#include "bench/ratio.hpp"

namespace qc::bench {

void register_throughput();  // bench/throughput.cpp

namespace {

// The bench vectors as structure-of-arrays, plus output arrays.
template <class T>
struct Soa {
  std::vector<T> x, y, z, ox, oy, oz;
  explicit Soa(const std::vector<Vec3<T>>& v) : ox(v.size()), oy(v.size()), oz(v.size()) {
    for (const auto& e : v) x.push_back(e.x), y.push_back(e.y), z.push_back(e.z);
  }
};

template <class T>
constexpr const char* tname = sizeof(T) == 4 ? "float" : "double";

// For the batch table's AVX2 rows: the batch API with its AVX-512 kernels
// switched off for one call, so it runs the AVX2 kernels a CPU without
// AVX-512 would.
struct NoAvx512 {
  bool was = detail::avx512_kernels_switch();
  NoAvx512() { detail::avx512_kernels_switch() = false; }
  ~NoAvx512() { detail::avx512_kernels_switch() = was; }
  NoAvx512(const NoAvx512&) = delete;
  NoAvx512& operator=(const NoAvx512&) = delete;
};

// One op call per iteration on input i (cycling through N), result kept alive
// with DoNotOptimize (which also clobbers memory, so loads are not hoisted).
// The inputs of the single-op benchmarks being registered: the random set,
// or (op names prefixed "structured_") the structured one (bench/data.hpp).
struct SingleInputs {
  Inputs kind = Inputs::random;
  std::string prefix;
};
SingleInputs single_inputs;

template <class T, class F>
void single(const std::string& op, const std::string& lib, F f) {
  const std::string name = single_inputs.prefix + op + "/" + lib + "<" + tname<T> + ">";
  const Inputs kind = single_inputs.kind;
  benchmark::RegisterBenchmark(name.c_str(), [f, kind](benchmark::State& st) {
    const Data<T>& d = kind == Inputs::structured ? structured_data<T>() : data<T>();
    std::size_t i = 0;
    for (auto _ : st) {
      auto r = f(d, i);
      benchmark::DoNotOptimize(r);
      i = (i + 1) & mask;
    }
    st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()));
  })->Unit(benchmark::kNanosecond);
}

// A loop over all N elements per iteration; reported per element.
template <class T, class Out, class F>
void batch(const std::string& op, const std::string& lib, F f) {
  const std::string name = "batch_" + op + "/" + lib + "<" + tname<T> + ">";
  benchmark::RegisterBenchmark(name.c_str(), [f](benchmark::State& st) {
    const Data<T>& d = data<T>();
    std::vector<Out> out(N);
    std::size_t k = 0;
    for (auto _ : st) {
      benchmark::DoNotOptimize(out.data());
      f(d, k, out.data());
      benchmark::ClobberMemory();
      k = (k + 1) & mask;
    }
    st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * N));
    st.counters["elems"] = static_cast<double>(N);
  })->Unit(benchmark::kMicrosecond);
}

// A batch-API loop, and on a CPU with AVX-512 the same loop with those
// kernels switched off as lib + "-avx2" (the AVX2 rows).
template <class T, class Out, class F>
void batch_api(const std::string& op, const std::string& lib, F f) {
  batch<T, Out>(op, lib, f);
  if (detail::cpu_has_avx512())
    batch<T, Out>(op, lib + "-avx2", [f](const Data<T>& d, std::size_t k, Out* out) {
      const NoAvx512 off;
      f(d, k, out);
    });
}


template <class T>
void register_single_ops() {
  using D = Data<T>;
  using EQ = typename D::EQ;
  using EV = typename D::EV;
  using EAA = Eigen::AngleAxis<T>;
  using GQ = typename D::GQ;
  using GV = typename D::GV;
  const EulerOrder XYZ{Axis::X, Axis::Y, Axis::Z, Frame::intrinsic};
  auto j = [](std::size_t i) { return (i + 1) & mask; };

  single<T>("mul", "qc", [](const D& d, std::size_t i) { return mul(d.q[i], d.p[i]); });
  single<T>("mul", "eigen", [](const D& d, std::size_t i) { return EQ(d.eq[i] * d.ep[i]); });
  single<T>("mul", "glm", [](const D& d, std::size_t i) { return GQ(d.gq[i] * d.gp[i]); });

  single<T>("conjugate", "qc", [](const D& d, std::size_t i) { return conjugate(d.q[i]); });
  single<T>("conjugate", "eigen", [](const D& d, std::size_t i) { return EQ(d.eq[i].conjugate()); });
  single<T>("conjugate", "glm", [](const D& d, std::size_t i) { return glm::conjugate(d.gq[i]); });

  single<T>("inverse", "qc", [](const D& d, std::size_t i) { return inverse(d.q[i]); });
  single<T>("inverse", "eigen", [](const D& d, std::size_t i) { return EQ(d.eq[i].inverse()); });
  single<T>("inverse", "glm", [](const D& d, std::size_t i) { return glm::inverse(d.gq[i]); });

  single<T>("norm", "qc", [](const D& d, std::size_t i) { return norm(d.q[i]); });
  single<T>("norm", "eigen", [](const D& d, std::size_t i) { return d.eq[i].norm(); });
  single<T>("norm", "glm", [](const D& d, std::size_t i) { return glm::length(d.gq[i]); });

  single<T>("normalize", "qc", [](const D& d, std::size_t i) { return normalize(d.q[i]); });
  single<T>("normalize", "eigen", [](const D& d, std::size_t i) { return EQ(d.eq[i].normalized()); });
  single<T>("normalize", "glm", [](const D& d, std::size_t i) { return glm::normalize(d.gq[i]); });

  single<T>("dot", "qc", [](const D& d, std::size_t i) { return dot(d.q[i], d.p[i]); });
  single<T>("dot", "eigen", [](const D& d, std::size_t i) { return d.eq[i].dot(d.ep[i]); });
  single<T>("dot", "glm", [](const D& d, std::size_t i) { return glm::dot(d.gq[i], d.gp[i]); });

  single<T>("rotate", "qc", [](const D& d, std::size_t i) { return rotate(d.q[i], d.v[i]); });
  single<T>("rotate", "eigen", [](const D& d, std::size_t i) { return EV(d.eq[i] * d.ev[i]); });
  single<T>("rotate", "glm", [](const D& d, std::size_t i) { return GV(d.gq[i] * d.gv[i]); });

  single<T>("to_matrix", "qc", [](const D& d, std::size_t i) { return to_matrix(d.q[i]); });
  single<T>("to_matrix", "eigen", [](const D& d, std::size_t i) { return typename D::EM(d.eq[i].toRotationMatrix()); });
  single<T>("to_matrix", "glm", [](const D& d, std::size_t i) { return glm::mat3_cast(d.gq[i]); });

  single<T>("to_matrix4", "qc", [](const D& d, std::size_t i) { return to_matrix4(d.q[i]); });
  single<T>("to_matrix4", "eigen", [](const D& d, std::size_t i) {
    return Eigen::Matrix<T, 4, 4>(Eigen::Transform<T, 3, Eigen::Affine>(d.eq[i]).matrix());
  });
  single<T>("to_matrix4", "glm", [](const D& d, std::size_t i) { return glm::mat4_cast(d.gq[i]); });

  single<T>("from_matrix", "qc", [](const D& d, std::size_t i) { return from_matrix(d.m[i]); });
  single<T>("from_matrix", "eigen", [](const D& d, std::size_t i) { return EQ(d.em[i]); });
  single<T>("from_matrix", "glm", [](const D& d, std::size_t i) { return glm::quat_cast(d.gm[i]); });

  single<T>("from_axis_angle", "qc", [](const D& d, std::size_t i) { return from_axis_angle(d.axis[i], d.a[i]); });
  single<T>("from_axis_angle", "eigen", [](const D& d, std::size_t i) { return EQ(EAA(d.a[i], d.eaxis[i])); });
  single<T>("from_axis_angle", "glm", [](const D& d, std::size_t i) { return glm::angleAxis(d.a[i], d.gaxis[i]); });

  single<T>("to_axis_angle", "qc", [](const D& d, std::size_t i) { return to_axis_angle(d.q[i]); });
  single<T>("to_axis_angle", "eigen", [](const D& d, std::size_t i) { return EAA(d.eq[i]); });
  single<T>("to_axis_angle", "glm", [](const D& d, std::size_t i) {
    return std::pair<GV, T>(glm::axis(d.gq[i]), glm::angle(d.gq[i]));
  });

  // Euler: qc and Eigen intrinsic XYZ; GLM's quat(vec3) is extrinsic xyz
  // (the only order it has: the same cost shape).
  single<T>("from_euler", "qc", [XYZ](const D& d, std::size_t i) { return from_euler(d.ang[i], XYZ); });
  single<T>("from_euler", "eigen", [](const D& d, std::size_t i) {
    const auto& a = d.ang[i];
    return EQ(EAA(a.x, EV::UnitX()) * EAA(a.y, EV::UnitY()) * EAA(a.z, EV::UnitZ()));
  });
  single<T>("from_euler", "glm", [](const D& d, std::size_t i) { return GQ(d.gang[i]); });

  single<T>("to_euler", "qc", [XYZ](const D& d, std::size_t i) { return to_euler(d.q[i], XYZ); });
  single<T>("to_euler", "eigen", [](const D& d, std::size_t i) {
    return EV(d.eq[i].toRotationMatrix().eulerAngles(0, 1, 2));
  });
  single<T>("to_euler", "glm", [](const D& d, std::size_t i) {
    T a, b, c;
    glm::extractEulerAngleXYZ(glm::mat4_cast(d.gq[i]), a, b, c);
    return GV(a, b, c);
  });

  single<T>("euler_to_matrix", "qc", [XYZ](const D& d, std::size_t i) { return euler_to_matrix(d.ang[i], XYZ); });
  single<T>("euler_to_matrix", "eigen", [](const D& d, std::size_t i) {
    const auto& a = d.ang[i];
    return typename D::EM(EAA(a.x, EV::UnitX()).toRotationMatrix() * EAA(a.y, EV::UnitY()).toRotationMatrix() *
                          EAA(a.z, EV::UnitZ()).toRotationMatrix());
  });
  single<T>("euler_to_matrix", "glm", [](const D& d, std::size_t i) {
    const auto& a = d.gang[i];
    return glm::mat<3, 3, T>(glm::eulerAngleXYZ(a.x, a.y, a.z));
  });

  // nlerp: Eigen has none; GLM's normalize(lerp) has no shorter-arc selection.
  single<T>("nlerp", "qc", [j](const D& d, std::size_t i) { return nlerp(d.q[i], d.p[j(i)], d.t[i]); });
  single<T>("nlerp", "glm", [j](const D& d, std::size_t i) {
    return glm::normalize(glm::lerp(d.gq[i], d.gp[j(i)], d.t[i]));
  });

  single<T>("slerp", "qc", [j](const D& d, std::size_t i) { return slerp(d.q[i], d.p[j(i)], d.t[i]); });
  single<T>("slerp", "eigen", [j](const D& d, std::size_t i) { return EQ(d.eq[i].slerp(d.t[i], d.ep[j(i)])); });
  single<T>("slerp", "glm", [j](const D& d, std::size_t i) { return glm::slerp(d.gq[i], d.gp[j(i)], d.t[i]); });

  // Unit vector pairs (GLM's rotation() requires unit inputs).
  single<T>("from_two_vectors", "qc", [j](const D& d, std::size_t i) { return from_two_vectors(d.axis[i], d.axis[j(i)]); });
  single<T>("from_two_vectors", "eigen", [j](const D& d, std::size_t i) {
    return EQ(EQ::FromTwoVectors(d.eaxis[i], d.eaxis[j(i)]));
  });
  single<T>("from_two_vectors", "glm", [j](const D& d, std::size_t i) { return glm::rotation(d.gaxis[i], d.gaxis[j(i)]); });

  // look_rotation: Eigen has none.
  single<T>("look_rotation", "qc", [](const D& d, std::size_t i) { return look_rotation(d.v[i], d.w[i]); });
  single<T>("look_rotation", "glm", [](const D& d, std::size_t i) { return glm::quatLookAtLH(d.gv[i], d.gw[i]); });

  single<T>("forward", "qc", [](const D& d, std::size_t i) { return forward(d.q[i]); });
  single<T>("forward", "eigen", [](const D& d, std::size_t i) { return EV(d.eq[i] * EV::UnitZ()); });
  single<T>("forward", "glm", [](const D& d, std::size_t i) { return GV(d.gq[i] * GV(0, 0, 1)); });
  single<T>("up", "qc", [](const D& d, std::size_t i) { return up(d.q[i]); });
  single<T>("up", "eigen", [](const D& d, std::size_t i) { return EV(d.eq[i] * EV::UnitY()); });
  single<T>("up", "glm", [](const D& d, std::size_t i) { return GV(d.gq[i] * GV(0, 1, 0)); });
  single<T>("right", "qc", [](const D& d, std::size_t i) { return right(d.q[i]); });
  single<T>("right", "eigen", [](const D& d, std::size_t i) { return EV(d.eq[i] * EV::UnitX()); });
  single<T>("right", "glm", [](const D& d, std::size_t i) { return GV(d.gq[i] * GV(1, 0, 0)); });
}

template <class T>
void register_ops() {
  using D = Data<T>;
  using EQ = typename D::EQ;
  using EV = typename D::EV;
  using GQ = typename D::GQ;
  using GV = typename D::GV;
  single_inputs = {Inputs::random, ""};
  register_single_ops<T>();
  single_inputs = {Inputs::structured, "structured_"};
  register_single_ops<T>();
  single_inputs = {};

  // ---- batch loops (per element) ----
  // rotate N vectors by ONE quaternion (q changes every iteration).
  batch_api<T, Vec3<T>>("rotate_1xN", "qc", [](const D& d, std::size_t k, Vec3<T>* out) {
    rotate_batch(d.q[k], std::span<const Vec3<T>>(d.v), std::span<Vec3<T>>(out, N));
  });
  batch_api<T, T>("rotate_1xN", "qc-soa", [](const D& d, std::size_t k, T*) {
    static thread_local Soa<T> s(d.v);
    rotate_batch(d.q[k], Vec3SoaConst<T>{s.x.data(), s.y.data(), s.z.data(), N},
                 Vec3Soa<T>{s.ox.data(), s.oy.data(), s.oz.data(), N});
    benchmark::DoNotOptimize(s.ox.data());
  });
  batch<T, Vec3<T>>("rotate_1xN", "qc-loop", [](const D& d, std::size_t k, Vec3<T>* out) {
    const Quat<T> q = d.q[k];
    for (std::size_t i = 0; i < N; ++i) out[i] = rotate(q, d.v[i]);
  });
  batch<T, EV>("rotate_1xN", "eigen", [](const D& d, std::size_t k, EV* out) {
    const EQ q = d.eq[k];
    for (std::size_t i = 0; i < N; ++i) out[i] = q * d.ev[i];
  });
  batch<T, GV>("rotate_1xN", "glm", [](const D& d, std::size_t k, GV* out) {
    const GQ q = d.gq[k];
    for (std::size_t i = 0; i < N; ++i) out[i] = q * d.gv[i];
  });
  // The idiom users write for many vectors: convert to a matrix once.
  batch<T, EV>("rotate_1xN", "eigen-matrix", [](const D& d, std::size_t k, EV* out) {
    const typename D::EM m = d.eq[k].toRotationMatrix();
    for (std::size_t i = 0; i < N; ++i) out[i] = m * d.ev[i];
  });
  batch<T, GV>("rotate_1xN", "glm-matrix", [](const D& d, std::size_t k, GV* out) {
    const glm::mat<3, 3, T> m = glm::mat3_cast(d.gq[k]);
    for (std::size_t i = 0; i < N; ++i) out[i] = m * d.gv[i];
  });
  batch_api<T, Vec3<T>>("rotate_NxN", "qc", [](const D& d, std::size_t, Vec3<T>* out) {
    rotate_batch(std::span<const Quat<T>>(d.q), std::span<const Vec3<T>>(d.v), std::span<Vec3<T>>(out, N));
  });
  batch<T, Vec3<T>>("rotate_NxN", "qc-loop", [](const D& d, std::size_t, Vec3<T>* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = rotate(d.q[i], d.v[i]);
  });
  batch<T, EV>("rotate_NxN", "eigen", [](const D& d, std::size_t, EV* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = d.eq[i] * d.ev[i];
  });
  batch<T, GV>("rotate_NxN", "glm", [](const D& d, std::size_t, GV* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = d.gq[i] * d.gv[i];
  });

  batch_api<T, Quat<T>>("mul_N", "qc", [](const D& d, std::size_t, Quat<T>* out) {
    mul_batch(std::span<const Quat<T>>(d.q), std::span<const Quat<T>>(d.p), std::span<Quat<T>>(out, N));
  });
  batch<T, Quat<T>>("mul_N", "qc-loop", [](const D& d, std::size_t, Quat<T>* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = mul(d.q[i], d.p[i]);
  });
  batch<T, EQ>("mul_N", "eigen", [](const D& d, std::size_t, EQ* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = d.eq[i] * d.ep[i];
  });
  batch<T, GQ>("mul_N", "glm", [](const D& d, std::size_t, GQ* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = d.gq[i] * d.gp[i];
  });

  batch<T, Quat<T>>("from_matrix_N", "qc", [](const D& d, std::size_t, Quat<T>* out) {
    from_matrix_batch(std::span<const Mat3<T>>(d.m), std::span<Quat<T>>(out, N));
  });
  batch<T, Quat<T>>("from_matrix_N", "qc-loop", [](const D& d, std::size_t, Quat<T>* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = from_matrix(d.m[i]);
  });
  batch<T, EQ>("from_matrix_N", "eigen", [](const D& d, std::size_t, EQ* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = EQ(d.em[i]);
  });
  batch<T, GQ>("from_matrix_N", "glm", [](const D& d, std::size_t, GQ* out) {
    for (std::size_t i = 0; i < N; ++i) out[i] = glm::quat_cast(d.gm[i]);
  });
}

}  // namespace
}  // namespace qc::bench

int main(int argc, char** argv) {
  std::string md;
  bool throughput = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--qc_md=", 8) == 0)
      md = argv[i] + 8;
    else if (std::strcmp(argv[i], "--qc_throughput") == 0)
      throughput = true;
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  if (throughput) {
    qc::bench::register_throughput();
  } else {
    // Build the inputs before timing anything.
    (void)qc::bench::data<float>();
    (void)qc::bench::data<double>();
    (void)qc::bench::structured_data<float>();
    (void)qc::bench::structured_data<double>();
    qc::bench::register_ops<float>();
    qc::bench::register_ops<double>();
  }
  qc::bench::CollectingReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  benchmark::Shutdown();
  if (!throughput) {
    const std::string table = qc::bench::ratio_table(rep.results());
    std::printf("\n%s", table.c_str());
    if (!md.empty() && !qc::bench::write_markdown(md, table)) return 1;
  }
  return 0;
}
