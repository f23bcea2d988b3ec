// The exit codes of every softpinch command (README, `softpinch --help`).
#pragma once

namespace softpinch::io {

enum ExitCode : int {
  kExitDone = 0,               // finished, outputs written
  kExitNotConverged = 1,       // an analysis did not converge (outputs say so)
  kExitBadInput = 2,           // bad input or an I/O failure; nothing written
  kExitIntegrationFailed = 3,  // a run's own checks failed (status integration_failed)
  kExitInterrupted = 130,      // SIGINT or SIGTERM; earlier outputs kept
};

}  // namespace softpinch::io
