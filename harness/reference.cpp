// The reference dispatcher (harness/reference.hpp) over qc::ref (reference/).
#include "harness/reference.hpp"

#include "harness/metrics.hpp"

#include <mpfr.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <string_view>
#include <limits>

#include "harness/fastref.hpp"
#include "qc/ref/ref.hpp"

namespace qc::harness {

namespace {

namespace R = qc::ref;

// Per-thread argument and result storage, re-sized to the precision of each call.
struct Work {
  R::RQuat q0, q1, rq;
  R::RVec3 v0, v1, rv;
  R::RMat3 m, rm;
  R::RMat4 rm4;
  R::real s, rs;
  std::array<mpfr_srcptr, 16> out{};
  int n = 0;
};

Work& work() {
  static thread_local Work w;
  return w;
}

void load(R::real& r, double x) {
  R::fit(r);
  R::set(r, x);
}

// Unpack call.in per the op's argument kinds into the per-thread slots:
// quats into q0, q1; vec3 into v0, v1; mat3 into m; scalar into s; angles into v0.
void unpack(const Call& call, Work& w) {
  const OpSpec& sp = spec(call.op);
  int at = 0, nq = 0, nv = 0;
  for (int a = 0; a < sp.nargs; ++a) {
    switch (sp.args[static_cast<std::size_t>(a)]) {
      case Kind::quat: {
        R::RQuat& q = nq++ == 0 ? w.q0 : w.q1;
        load(q.x, call.in[at]), load(q.y, call.in[at + 1]), load(q.z, call.in[at + 2]), load(q.w, call.in[at + 3]);
        at += 4;
        break;
      }
      case Kind::vec3:
      case Kind::angles: {
        R::RVec3& v = nv++ == 0 ? w.v0 : w.v1;
        load(v.x, call.in[at]), load(v.y, call.in[at + 1]), load(v.z, call.in[at + 2]);
        at += 3;
        break;
      }
      case Kind::mat3:
        for (int i = 0; i < 9; ++i) load(w.m(i / 3, i % 3), call.in[at + i]);
        at += 9;
        break;
      case Kind::scalar:
        load(w.s, call.in[at]);
        at += 1;
        break;
      case Kind::mat4:
      case Kind::axis_angle:
        at += width(sp.args[static_cast<std::size_t>(a)]);  // not an argument kind of any op
        break;
    }
  }
}

// Flat view of the result per the op's result kind.
void flatten(Kind k, Work& w) {
  w.n = width(k);
  auto p = [](const R::real& x) { return R::m(x); };
  switch (k) {
    case Kind::scalar: w.out[0] = p(w.rs); break;
    case Kind::vec3:
    case Kind::angles: w.out[0] = p(w.rv.x), w.out[1] = p(w.rv.y), w.out[2] = p(w.rv.z); break;
    case Kind::quat: w.out[0] = p(w.rq.x), w.out[1] = p(w.rq.y), w.out[2] = p(w.rq.z), w.out[3] = p(w.rq.w); break;
    case Kind::mat3:
      for (int i = 0; i < 9; ++i) w.out[static_cast<std::size_t>(i)] = p(w.rm(i / 3, i % 3));
      break;
    case Kind::mat4:
      for (int i = 0; i < 16; ++i) w.out[static_cast<std::size_t>(i)] = p(w.rm4(i / 4, i % 4));
      break;
    case Kind::axis_angle: w.out[0] = p(w.rv.x), w.out[1] = p(w.rv.y), w.out[2] = p(w.rv.z), w.out[3] = p(w.rs); break;
  }
}

Status convert(R::Status s) {
  switch (s) {
    case R::Status::ok: return Status::ok;
    case R::Status::nan: return Status::nan;
    case R::Status::ambiguous: return Status::ambiguous;
    case R::Status::undefined: return Status::undefined;
  }
  return Status::undefined;
}

// Evaluate call at `bits`; the result is left in work().out[0..n).
Status evaluate(const Call& call, int bits) {
  Work& w = work();
  const OpSpec& sp = spec(call.op);
  const R::Precision guard(bits);
  const int nin = input_width(sp);
  bool finite = true;
  for (int i = 0; i < nin; ++i) finite = finite && std::isfinite(call.in[i]);
  flatten(sp.result, w);
  if (!finite) return Status::nan;
  unpack(call, w);
  R::Status st = R::Status::ok;
  switch (call.op) {
    case Op::mul: st = R::mul(w.rq, w.q0, w.q1); break;
    case Op::conjugate: st = R::conjugate(w.rq, w.q0); break;
    case Op::inverse: st = R::inverse(w.rq, w.q0); break;
    case Op::norm: st = R::norm(w.rs, w.q0); break;
    case Op::normalize: st = R::normalize(w.rq, w.q0); break;
    case Op::dot: st = R::dot(w.rs, w.q0, w.q1); break;
    case Op::rotate: st = R::rotate(w.rv, w.q0, w.v0); break;
    case Op::to_matrix: st = R::to_matrix(w.rm, w.q0); break;
    case Op::to_matrix4: st = R::to_matrix4(w.rm4, w.q0); break;
    case Op::from_matrix: st = R::from_matrix(w.rq, w.m); break;
    case Op::from_axis_angle: st = R::from_axis_angle(w.rq, w.v0, w.s); break;
    case Op::to_axis_angle: st = R::to_axis_angle(w.rv, w.rs, w.q0); break;
    case Op::from_euler: st = R::from_euler(w.rq, w.v0, call.order); break;
    case Op::to_euler: st = R::to_euler(w.rv, w.q0, call.order); break;
    case Op::euler_to_matrix: st = R::euler_to_matrix(w.rm, w.v0, call.order); break;
    case Op::nlerp: st = R::nlerp(w.rq, w.q0, w.q1, w.s); break;
    case Op::slerp: st = R::slerp(w.rq, w.q0, w.q1, w.s); break;
    case Op::from_two_vectors: st = R::from_two_vectors(w.rq, w.v0, w.v1); break;
    case Op::look_rotation: st = R::look_rotation(w.rq, w.v0, w.v1); break;
    case Op::forward: st = R::forward(w.rv, w.q0); break;
    case Op::up: st = R::up(w.rv, w.q0); break;
    case Op::right: st = R::right(w.rv, w.q0); break;
  }
  return convert(st);
}

}  // namespace

namespace {
RefMode env_mode() {
  static const RefMode m = [] {
    const char* e = std::getenv("QC_REFERENCE");
    return e && std::string_view(e) == "mpfr" ? RefMode::mpfr : RefMode::automatic;
  }();
  return m;
}
thread_local int tl_mode = -1;  // -1: the process default
}  // namespace

RefMode reference_mode() { return tl_mode < 0 ? env_mode() : static_cast<RefMode>(tl_mode); }
void set_reference_mode(RefMode m) { tl_mode = static_cast<int>(m); }

RefResult reference(const Call& call, int bits) {
  if (bits == working_bits && reference_mode() == RefMode::automatic) {
    RefResult r;
    if (fast_reference(call, r)) return r;
  }
  return reference_mpfr_only(call, bits);
}

namespace {
// Exact::tail of component i: (x - hi - lo) * 2^tail_shift, for |x| < tiny_exact.
void set_tail(RefResult& r, int i, mpfr_srcptr x) {
  if (!(std::fabs(r.hi[i]) < tiny_exact) || !std::isfinite(r.hi[i])) return;
  if (r.tail.n < r.hi.n) {
    const int from = r.tail.n;
    r.tail.n = r.hi.n;
    for (int k = from; k < r.tail.n; ++k) r.tail[k] = 0.0;
  }
  static thread_local mpfr_t d;
  static thread_local bool init = false;
  if (!init) mpfr_init2(d, 64), init = true;
  mpfr_set_prec(d, mpfr_get_prec(x) + 2200);  // x - hi - lo exact: all are multiples of x's quantum or 2^-1074
  mpfr_sub_d(d, x, r.hi[i], MPFR_RNDN);
  mpfr_sub_d(d, d, r.lo[i], MPFR_RNDN);
  mpfr_mul_2si(d, d, tail_shift, MPFR_RNDN);
  r.tail[i] = mpfr_get_d(d, MPFR_RNDN);
}
}  // namespace

RefResult reference_mpfr_only(const Call& call, int bits) {
  RefResult r;
  r.status = evaluate(call, bits);
  const Work& w = work();
  r.hi.n = r.lo.n = w.n;
  for (int i = 0; i < w.n; ++i) {
    if (r.status == Status::ok) {
      R::to_double_double(w.out[static_cast<std::size_t>(i)], r.hi[i], r.lo[i]);
      set_tail(r, i, w.out[static_cast<std::size_t>(i)]);
    } else {
      r.hi[i] = r.lo[i] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  return r;
}

Status reference_mpfr(const Call& call, int bits, mpfr_ptr const* out) {
  const Status s = evaluate(call, bits);
  const Work& w = work();
  for (int i = 0; i < w.n; ++i) {
    if (s == Status::ok)
      mpfr_set(out[i], w.out[static_cast<std::size_t>(i)], MPFR_RNDN);
    else
      mpfr_set_nan(out[i]);
  }
  return s;
}

std::vector<std::string> reference_text(const Call& call, int digits) {
  const Status s = evaluate(call, working_bits);
  const Work& w = work();
  std::vector<std::string> text;
  text.reserve(static_cast<std::size_t>(w.n));
  for (int i = 0; i < w.n; ++i) {
    if (s != Status::ok) {
      text.emplace_back(status_name(s));
      continue;
    }
    char* str = nullptr;
    if (mpfr_asprintf(&str, "%.*Re", digits > 1 ? digits - 1 : 0, w.out[static_cast<std::size_t>(i)]) < 0 || !str) {
      text.emplace_back("?");
      continue;
    }
    text.emplace_back(str);
    mpfr_free_str(str);
  }
  return text;
}

double round_to(double hi, double lo, Precision p) {
  // hi + lo exactly: both are multiples of 2^-1074 and below 2^1024.
  static thread_local R::real sum;
  mpfr_set_prec(R::m(sum), 2200);
  mpfr_set_d(R::m(sum), hi, MPFR_RNDN);
  mpfr_add_d(R::m(sum), R::m(sum), lo, MPFR_RNDN);
  return R::round_to_format(R::m(sum), p == Precision::f32 ? R::Format::f32 : R::Format::f64);
}

}  // namespace qc::harness
