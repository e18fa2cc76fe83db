// The plots of an experiment's output folder: the matplotlib script (tools/plot_sweep.py) and
// Fig. 5 (the goal poses, rendered) drawn into the folder before it is committed.
#pragma once

#include "knuckle/experiments/sweep.h"
#include "knuckle/io/files.h"

namespace knuckle {

// Commits the folder (the tables are complete either way), then reports a plot that failed.
void finish_folder(OutputFolder& out, const SweepOptions& o, bool goal_poses = false);

}  // namespace knuckle
