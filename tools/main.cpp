#include <cstdio>
#include <exception>

#include "tools/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"quatcheck: verified numerics and fuzz testing for 3D-rotation code"};
  app.require_subcommand(1);
  int rc = 0;
  qc::cli::add_list(app, rc);
  qc::cli::add_eval(app, rc);
  qc::cli::add_gate(app, rc);
  qc::cli::add_report(app, rc);
  qc::cli::add_merge(app, rc);
  qc::cli::add_sweep(app, rc);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const qc::cli::UsageError& e) {
    std::fprintf(stderr, "quatcheck: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quatcheck: error: %s\n", e.what());
    return 1;
  }
  return rc;
}
