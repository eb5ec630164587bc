// efish: command-line front end of the efish library. See `efish --help` and README.md.
#include <malloc.h>

#include <cstdio>
#include <exception>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/stop_signals.h"
#include "efish/core/version.h"

int main(int argc, char** argv) {
  // Large blocks from the heap, kept when freed: a fast electric step allocates ~2 MB of
  // matrices and frees them 20 times a simulated second, and glibc's defaults (an mmap for a
  // block over its adaptive threshold, the heap's top returned to the system past twice it)
  // made every step fault its pages in afresh (126 000 minor faults in the default run against
  // 19 000; docs/simulator.md, "One run").
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  CLI::App app{"efish: multi-physics simulator of an electric fish-like robot (Porez et al. 2011)"};
  app.set_version_flag("--version", std::string("efish ") + efish::Version());
  app.require_subcommand(0, 1);
  efish::cli::AddRun(app);
  efish::cli::AddConvergence(app);
  efish::cli::AddCurrents(app);
  efish::cli::AddEta(app);
  efish::cli::AddValidate(app);
  efish::cli::AddTable(app);
  efish::cli::AddCalibrate(app);
  efish::cli::AddPaper(app);
  efish::cli::AddServe(app);
  efish::cli::AddSweep(app);
  efish::cli::AddView(app);
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::fputs(app.help().c_str(), stdout);
      return 0;
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // one line, the documented exit status
    std::fprintf(stderr, "efish: %s (see efish --help)\n", e.what());
    return 1;
  } catch (const efish::Interrupted& e) {
    std::fprintf(stderr, "efish: %s\n", e.what());
    return 128 + e.signal();
  } catch (const efish::InputError& e) {
    std::fprintf(stderr, "efish: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "efish: internal error: %s\n", e.what());
    return 3;
  }
  return efish::cli::ExitStatus();
}
