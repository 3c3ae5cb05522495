// Writing a report directory without ever exposing half of one: every file
// is first written into a private staging directory inside --out, the plots
// and index.html are made there by reports/plot.py, and only when everything
// succeeded are the files renamed over the previous ones. Interrupted or
// failed runs remove their staging directory and leave the old report as it was.
#pragma once

#include <mpfr.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/version.hpp>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "tools/cli.hpp"
#include "tools/report/render.hpp"

#ifndef QC_SOURCE_DIR
#define QC_SOURCE_DIR "."
#endif

namespace qc::report {

namespace fs = std::filesystem;

// ---- interruption ----------------------------------------------------------------------
inline volatile std::sig_atomic_t g_interrupted = 0;
extern "C" inline void qc_report_on_signal(int) { g_interrupted = 1; }
inline void install_signal_handlers() {
  std::signal(SIGINT, qc_report_on_signal);
  std::signal(SIGTERM, qc_report_on_signal);
}
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

// ---- build description (deterministic for a given binary) --------------------------------
inline json build_info(const std::vector<const harness::Subject*>& subjects) {
  json b;
#if defined(__clang__)
  b["compiler"] = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  b["compiler"] = std::string("g++ ") + __VERSION__;
#else
  b["compiler"] = "unknown";
#endif
#ifdef QC_BUILD_TYPE
  b["build_type"] = QC_BUILD_TYPE;
#else
  b["build_type"] = "unknown";
#endif
#ifdef QC_CXX_FLAGS
  b["flags"] = QC_CXX_FLAGS;
#else
  b["flags"] = "unknown (reports/CMakeLists.txt passes them)";
#endif
  std::string fm;
#ifdef __FAST_MATH__
  fm += "fast-math ON";
#else
  fm += "no fast-math";
#endif
#ifdef __FMA__
  fm += ", FMA instructions enabled (-mfma)";
#else
  fm += ", no FMA instructions (baseline x86-64)";
#endif
  b["float_model"] = fm;
  json libs;
  libs["Boost"] = std::string(BOOST_LIB_VERSION);
  libs["MPFR"] = std::string(mpfr_get_version());
  libs["reference precision"] = std::to_string(harness::working_bits) + " bits";
  for (const auto* s : subjects)
    if (s->library == "eigen") libs["Eigen"] = s->version;
    else if (s->library == "glm") libs["GLM"] = s->version;
  b["libraries"] = libs;
  json subj = json::array();
  for (const auto* s : subjects) {
    json u = json::array();
    for (const auto& x : s->unsupported) u.push_back({{"op", std::string(harness::spec(x.op).name)}, {"reason", std::string(x.reason)}});
    subj.push_back({{"name", s->name()}, {"version", s->version}, {"gating", s->gating}, {"unsupported", u}});
  }
  b["subjects"] = subj;
  return b;
}

// ---- files -------------------------------------------------------------------------------------
inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + p.string());
  f << text;
  f.close();
  if (!f) throw std::runtime_error("error writing " + p.string());
}

// Creates --out (and parents) and a staging directory in it; a directory that
// cannot be created or written is a usage error (exit 2), detected before any work.
inline fs::path make_staging(const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw cli::UsageError("output directory '" + out.string() + "' cannot be created: " + (ec ? ec.message() : "not a directory"));
  // Staging directories of runs that died without cleaning up (SIGKILL, a
  // crash): removed when their process no longer exists.
  for (const auto& d : fs::directory_iterator(out, ec)) {
    const std::string n = d.path().filename().string();
    if (n.rfind(".staging-", 0) != 0 || n.size() == 9 || n.find_first_not_of("0123456789", 9) != std::string::npos) continue;
    const long pid = std::strtol(n.c_str() + 9, nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(d.path(), ec);
  }
  const fs::path st = out / (".staging-" + std::to_string(::getpid()));
  fs::remove_all(st, ec);
  if (!fs::create_directory(st, ec) || ec)
    throw cli::UsageError("output directory '" + out.string() + "' is not writable: " + (ec ? ec.message() : "cannot create a file there"));
  try {
    write_file(st / ".probe", "probe");
  } catch (const std::exception&) {
    fs::remove_all(st, ec);
    throw cli::UsageError("output directory '" + out.string() + "' is not writable");
  }
  fs::remove(st / ".probe", ec);
  return st;
}

struct StagingGuard {
  fs::path dir;
  bool keep = false;
  ~StagingGuard() {
    std::error_code ec;
    if (!keep && !dir.empty()) fs::remove_all(dir, ec);
  }
};

inline std::string python_interpreter() {
  if (const char* p = std::getenv("QC_PYTHON"); p && *p) return p;
  // Debian's interpreter carries python3-matplotlib; a pyenv or venv python3
  // earlier on PATH usually does not.
  if (fs::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

// Runs argv, returns its exit status (or 128 + signal). stdout/stderr inherited.
inline int run_process(const std::vector<std::string>& argv) {
  std::vector<char*> a;
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    ::execvp(a[0], a.data());
    std::fprintf(stderr, "quatcheck: cannot run %s\n", a[0]);
    ::_exit(127);
  }
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return 127;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return 127;
}

// Results layout: top-level members indented, each element of "cells" on one
// line (a diff then shows which cells changed; the file stays compact).
inline std::string dump(const json& j) {
  if (!j.is_object() || !j.contains("cells")) return j.dump(1) + "\n";
  std::string o = "{\n";
  bool first = true;
  for (const auto& [k, v] : j.items()) {
    o += first ? " " : ",\n ";
    first = false;
    o += json(k).dump() + ": ";
    if (k == "cells") {
      o += "[";
      for (std::size_t i = 0; i < v.size(); ++i) o += (i ? ",\n  " : "\n  ") + v[i].dump();
      o += v.empty() ? "]" : "\n ]";
    } else {
      std::string d = v.dump(1);
      for (std::size_t p = 0; (p = d.find('\n', p)) != std::string::npos; p += 2) d.insert(p + 1, " ");
      o += d;
    }
  }
  return o + "\n}\n";
}

inline fs::path default_coverage_path() {
  for (const char* p : {"build/coverage/coverage.json", "reports/coverage.json"}) {
    const fs::path f = fs::path(QC_SOURCE_DIR) / p;
    if (fs::exists(f)) return f;
  }
  return fs::path(QC_SOURCE_DIR) / "build/coverage/coverage.json";
}

// Publishes a full report (results.json, metadata.json and, unless json_only,
// summary.md, tables.html-made index.html) into `out`.
inline void publish(const fs::path& out, const fs::path& staging, const json& results, const json& metadata, bool json_only) {
  StagingGuard guard{staging};
  std::vector<std::string> files{"results.json", "metadata.json"};
  write_file(staging / "results.json", dump(results));
  write_file(staging / "metadata.json", dump(metadata));
  if (!json_only) {
    SideFiles side{QC_SOURCE_DIR, (fs::path(QC_SOURCE_DIR) / "reports/sweeps.json").string(), default_coverage_path().string()};
    const auto sections = build_sections(results, metadata, side);
    write_file(staging / "summary.md", render_md(sections, "quatcheck precision report"));
    write_file(staging / "tables.html", render_html(sections));
    files.push_back("summary.md");
    const int rc = run_process({python_interpreter(), std::string(QC_SOURCE_DIR) + "/reports/plot.py", "--results",
                                (staging / "results.json").string(), "--tables", (staging / "tables.html").string(),
                                "--template", std::string(QC_SOURCE_DIR) + "/reports/template.html", "--out",
                                (staging / "index.html").string()});
    if (g_interrupted) throw Interrupted();
    if (rc != 0 || !fs::exists(staging / "index.html"))
      throw std::runtime_error(fmt::format("reports/plot.py failed (exit {}); the previous report in {} is left as it was", rc, out.string()));
    fs::remove(staging / "tables.html");
    files.push_back("index.html");
  }
  if (g_interrupted) throw Interrupted();
  // Commit point: results.json last, so a reader seeing a new results.json sees a complete set.
  std::rotate(files.begin(), files.begin() + 1, files.end());
  for (const auto& f : files) fs::rename(staging / f, out / f);
}

}  // namespace qc::report
