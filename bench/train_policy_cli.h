// `fdbench train-policy`: the command's options and its thin entry over
// policies::learned::TrainPolicy (STYLE.md 4).
#pragma once

#include <vector>

#include "bench/cli.h"

namespace fdb::bench {

extern const std::vector<OptionSpec> kTrainPolicyOptions;
// argv[2..] are the options; returns the exit code, throws fdb::Error on bad input
int TrainPolicyCommand(int argc, char** argv);

}  // namespace fdb::bench
