// Seed corpus and dictionary generator for the fuzz targets.
//
//   qc_fuzz_seedgen FUZZ_DIR target:family:selection...
//
// writes FUZZ_DIR/corpus/<target>/seed-<op>-<case>-<f32|f64>[-p] (the input
// layout of fuzz/fuzz_core.hpp) and FUZZ_DIR/dict/<target>.dict. Deterministic;
// the outputs are committed (fuzz.seeds.committed checks they are current).
// Cases per argument kind: exact half-turns, branch ties, gimbal lock,
// antipodal pairs, subnormals, NaN/Inf, +-0, huge.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "fuzz/select.hpp"

namespace {

using qc::harness::Kind;
using qc::harness::OpSpec;
using ld = long double;

constexpr ld nan_v = std::numeric_limits<ld>::quiet_NaN();
constexpr ld inf_v = std::numeric_limits<ld>::infinity();
constexpr ld pi = std::numbers::pi_v<ld>;
// Placeholders resolved per precision when encoding.
constexpr ld tiny_mark = -12345.0L;  // the smallest subnormal of the target
constexpr ld huge_mark = -54321.0L;  // the largest finite value of the target

struct Value {
  std::string name;
  std::vector<ld> v;
};

const ld r2 = std::sqrt(0.5L);

std::vector<Value> quats() {
  return {
      {"identity", {0, 0, 0, 1}},
      {"half_x", {1, 0, 0, 0}},
      {"half_diag", {r2, r2, 0, 0}},
      {"half_tie3", {1 / std::sqrt(3.0L), 1 / std::sqrt(3.0L), 1 / std::sqrt(3.0L), 0}},
      {"tie_all", {0.5L, 0.5L, 0.5L, 0.5L}},
      {"near_half", {std::sin(pi / 2 - 1e-6L), 0, 0, std::cos(pi / 2 - 1e-6L)}},
      {"near_id", {1e-7L, -2e-7L, 3e-8L, 1}},
      {"neg_w", {0.1L, 0.2L, 0.3L, -std::sqrt(1 - 0.14L)}},
      {"gimbal_y", {0, r2, 0, r2}},
      {"drifted", {0, 0, 0, 1.001L}},
      {"zero", {0, 0, 0, 0}},
      {"negzero", {-0.0L, -0.0L, -0.0L, -0.0L}},
      {"subnormal", {tiny_mark, 0, tiny_mark, tiny_mark}},
      {"huge", {huge_mark, huge_mark, 0, huge_mark}},
      {"nan", {nan_v, 0, 0, 1}},
      {"inf", {0, 0, 0, inf_v}},
      {"neginf", {-inf_v, 0.5L, 0, 0.5L}},
  };
}

std::vector<Value> vec3s() {
  return {
      {"x", {1, 0, 0}},         {"y", {0, 1, 0}},           {"z", {0, 0, 1}},
      {"diag", {1, 1, 1}},      {"negx", {-1, 0, 0}},       {"skew", {0.3L, -0.4L, 1.2L}},
      {"zero", {0, 0, 0}},      {"subnormal", {tiny_mark, tiny_mark, 0}},
      {"huge", {huge_mark, 1, huge_mark}},                  {"nan", {0, nan_v, 0}},
      {"inf", {inf_v, 0, 0}},
  };
}

std::vector<Value> scalars() {
  return {
      {"zero", {0}},   {"one", {1}},        {"half", {0.5L}},   {"pi", {pi}},     {"negpi", {-pi}},
      {"twopi", {2 * pi}}, {"tiny", {1e-30L}}, {"negzero", {-0.0L}}, {"huge", {huge_mark}},
      {"subnormal", {tiny_mark}}, {"nan", {nan_v}}, {"inf", {inf_v}}, {"beyond", {1.5L}},
  };
}

std::vector<Value> angles() {
  return {
      {"zero", {0, 0, 0}},
      {"small", {0.1L, 0.2L, 0.3L}},
      {"gimbal_pos", {0.3L, pi / 2, -0.2L}},
      {"gimbal_neg", {0.3L, -pi / 2, 0.4L}},
      {"gimbal_zero", {0.5L, 0, 0.25L}},  // proper-Euler singularity
      {"gimbal_pi", {0.5L, pi, 0.25L}},
      {"half_turns", {pi, pi, pi}},
      {"near_gimbal", {0.1L, pi / 2 - 1e-7L, 0.2L}},
      {"huge", {huge_mark, 0, 0}},
      {"subnormal", {tiny_mark, tiny_mark, tiny_mark}},
      {"nan", {0, nan_v, 0}},
      {"inf", {0, 0, -inf_v}},
  };
}

std::vector<Value> mat3s() {
  return {
      {"identity", {1, 0, 0, 0, 1, 0, 0, 0, 1}},
      {"half_x", {1, 0, 0, 0, -1, 0, 0, 0, -1}},
      {"half_z", {-1, 0, 0, 0, -1, 0, 0, 0, 1}},
      {"half_diag_tie", {0, 1, 0, 1, 0, 0, 0, 0, -1}},  // R00 == R11: branch tie
      {"perm", {0, 0, 1, 1, 0, 0, 0, 1, 0}},            // trace 0: all branches tie
      {"rot_z90", {0, -1, 0, 1, 0, 0, 0, 0, 1}},
      {"reflection", {-1, 0, 0, 0, 1, 0, 0, 0, 1}},
      {"scaled", {2, 0, 0, 0, 2, 0, 0, 0, 2}},
      {"non_ortho", {1, 1e-4L, 0, 0, 1, 0, 0, 0, 1}},
      {"zero", {0, 0, 0, 0, 0, 0, 0, 0, 0}},
      {"subnormal", {tiny_mark, 0, 0, 0, tiny_mark, 0, 0, 0, tiny_mark}},
      {"huge", {huge_mark, 0, 0, 0, huge_mark, 0, 0, 0, 1}},
      {"nan", {1, 0, 0, 0, nan_v, 0, 0, 0, 1}},
      {"inf", {inf_v, 0, 0, 0, 1, 0, 0, 0, 1}},
  };
}

std::vector<Value> values_of(Kind k) {
  switch (k) {
    case Kind::quat: return quats();
    case Kind::vec3: return vec3s();
    case Kind::scalar: return scalars();
    case Kind::angles: return angles();
    case Kind::mat3: return mat3s();
    default: return {};
  }
}

Value negate(const Value& a) {
  Value n{"neg_" + a.name, a.v};
  for (auto& x : n.v) x = (x == tiny_mark || x == huge_mark) ? x : -x;
  return n;
}

struct Case {
  std::string name;
  std::vector<ld> v;
};

// The cases of one op: each argument's values cycled together (argument 0
// value i with argument 1 value i + 1, ...), plus antipodal / parallel /
// antiparallel pairs for ops taking two quaternions or two vectors.
std::vector<Case> cases_of(const OpSpec& s) {
  std::vector<std::vector<Value>> lists;
  std::size_t longest = 0;
  for (int a = 0; a < s.nargs; ++a) {
    lists.push_back(values_of(s.args[static_cast<std::size_t>(a)]));
    longest = std::max(longest, lists.back().size());
  }
  std::vector<Case> out;
  for (std::size_t i = 0; i < longest; ++i) {
    Case c;
    for (std::size_t a = 0; a < lists.size(); ++a) {
      const Value& v = lists[a][(i + a) % lists[a].size()];
      c.name += (a ? "." : "") + v.name;
      c.v.insert(c.v.end(), v.v.begin(), v.v.end());
    }
    out.push_back(c);
  }
  const bool pair = s.nargs >= 2 && s.args[0] == s.args[1] && (s.args[0] == Kind::quat || s.args[0] == Kind::vec3);
  if (pair) {
    const auto& l = lists[0];
    for (std::size_t i = 0; i < std::min<std::size_t>(4, l.size()); ++i) {
      for (const Value& b : {negate(l[i]), l[i]}) {  // antipodal / antiparallel, and equal / parallel
        Case c{l[i].name + "." + b.name, l[i].v};
        c.v.insert(c.v.end(), b.v.begin(), b.v.end());
        for (std::size_t a = 2; a < lists.size(); ++a) {  // e.g. t of slerp: 0.5
          const Value& t = lists[a][2 % lists[a].size()];
          c.name += "." + t.name;
          c.v.insert(c.v.end(), t.v.begin(), t.v.end());
        }
        out.push_back(c);
      }
    }
  }
  return out;
}

template <class T>
void put(std::string& bytes, ld x) {
  T t;
  if (x == tiny_mark) t = std::numeric_limits<T>::denorm_min();
  else if (x == huge_mark) t = std::numeric_limits<T>::max();
  else t = static_cast<T>(x);
  char b[sizeof(T)];
  std::memcpy(b, &t, sizeof t);
  bytes.append(b, sizeof b);
}

void write_file(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Dictionary: float and double bit patterns worth splicing in, plus the
// header bytes (flags: 0 float, 1 double, 2 float projected, 3 double projected).
std::string dictionary() {
  std::string d = "# Interesting IEEE bit patterns (little-endian), generated by fuzz/seedgen.cpp.\n";
  auto esc = [](const char* b, std::size_t n) {
    std::string s;
    char h[8];
    for (std::size_t i = 0; i < n; ++i) {
      std::snprintf(h, sizeof h, "\\x%02x", static_cast<unsigned char>(b[i]));
      s += h;
    }
    return s;
  };
  const std::vector<std::pair<std::string, ld>> vals = {
      {"zero", 0},
      {"negzero", -0.0L},
      {"one", 1},
      {"negone", -1},
      {"half", 0.5L},
      {"two", 2},
      {"sqrt_half", r2},
      {"pi", pi},
      {"half_pi", pi / 2},
      {"two_pi", 2 * pi},
      {"inf", inf_v},
      {"neginf", -inf_v},
      {"nan", nan_v},
      {"subnormal_min", tiny_mark},
      {"max", huge_mark},
  };
  for (const auto& [name, x] : vals) {
    std::string f, g;
    put<float>(f, x);
    put<double>(g, x);
    d += "f_" + name + "=\"" + esc(f.data(), f.size()) + "\"\n";
    d += "d_" + name + "=\"" + esc(g.data(), g.size()) + "\"\n";
  }
  auto raw32 = [&](const char* name, std::uint32_t u) {
    d += std::string(name) + "=\"" + esc(reinterpret_cast<const char*>(&u), 4) + "\"\n";
  };
  auto raw64 = [&](const char* name, std::uint64_t u) {
    d += std::string(name) + "=\"" + esc(reinterpret_cast<const char*>(&u), 8) + "\"\n";
  };
  raw32("f_one_minus_ulp", 0x3f7fffffu);
  raw32("f_one_plus_ulp", 0x3f800001u);
  raw32("f_min_normal", 0x00800000u);
  raw32("f_max_subnormal", 0x007fffffu);
  raw32("f_snan", 0x7f800001u);
  raw64("d_one_minus_ulp", 0x3fefffffffffffffull);
  raw64("d_one_plus_ulp", 0x3ff0000000000001ull);
  raw64("d_min_normal", 0x0010000000000000ull);
  raw64("d_max_subnormal", 0x000fffffffffffffull);
  raw64("d_snan", 0x7ff0000000000001ull);
  d += "hdr_float=\"\\x00\"\nhdr_double=\"\\x01\"\nhdr_float_projected=\"\\x02\"\nhdr_double_projected=\"\\x03\"\n";
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s FUZZ_DIR target:family:selection...\n", argv[0]);
    return 2;
  }
  const std::filesystem::path root(argv[1]);
  std::filesystem::create_directories(root / "dict");
  const std::string dict = dictionary();
  for (int i = 2; i < argc; ++i) {
    const std::string spec = argv[i];
    const auto c1 = spec.find(':');
    const auto c2 = spec.find(':', c1 == std::string::npos ? c1 : c1 + 1);
    if (c1 == std::string::npos || c2 == std::string::npos) {
      std::fprintf(stderr, "bad target spec '%s' (target:family:selection)\n", spec.c_str());
      return 2;
    }
    const std::string target = spec.substr(0, c1), family = spec.substr(c1 + 1, c2 - c1 - 1),
                      selection = spec.substr(c2 + 1);
    std::string error;
    const auto ops = qc::fuzz::select_ops(family, selection, error);
    if (!ops) {
      std::fprintf(stderr, "%s: %s\n", target.c_str(), error.c_str());
      return 2;
    }
    const auto dir = root / "corpus" / target;
    std::filesystem::create_directories(dir);
    int count = 0;
    for (std::size_t k = 0; k < ops->size(); ++k) {
      const OpSpec& s = *(*ops)[k];
      const auto cases = cases_of(s);
      for (std::size_t ci = 0; ci < cases.size(); ++ci) {
        const Case& c = cases[ci];
        // Euler ops cycle through the 24 orders; precision alternates and every
        // third case is projected, so each mode has seeds.
        const int order = s.takes_order ? static_cast<int>((ci * 7 + k * 5) % 24) : 0;
        const int prec = static_cast<int>((ci + k) % 2);
        const bool project = ci % 3 == 2;
        std::string bytes;
        bytes += static_cast<char>(k);
        bytes += static_cast<char>(prec | (project ? 2 : 0));
        bytes += static_cast<char>(order);
        for (ld x : c.v) prec ? put<double>(bytes, x) : put<float>(bytes, x);
        std::string name = "seed-" + std::string(s.name) + "-" + c.name + (prec ? "-f64" : "-f32");
        if (s.takes_order) name += std::string("-") + qc::name_chars(qc::euler_order(order)).data();
        if (project) name += "-p";
        write_file(dir / name, bytes);
        ++count;
      }
    }
    std::ofstream(root / "dict" / (target + ".dict"), std::ios::trunc) << dict;
    std::printf("%s: %d seeds\n", target.c_str(), count);
  }
  return 0;
}
