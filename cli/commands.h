#pragma once
// The drcmpc subcommands, one file each. argc/argv are the whole command line; each returns the
// process exit code (0 success, 1 the run found a problem, 2 bad usage or input).
namespace drcmpc::cli {

int simulateCommand(int argc, char** argv);
int trainCommand(int argc, char** argv);
int studyCommand(int argc, char** argv);   // study, study merge
int reportCommand(int argc, char** argv);  // report

}  // namespace drcmpc::cli
