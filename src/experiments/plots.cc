#include "knuckle/experiments/plots.h"

#include <exception>
#include <stdexcept>
#include <string>

#include "knuckle/io/child_process.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {
namespace {

// Draws the plots into the folder being built, so they appear with it or not at all.
// Returns "" or why the plots were not drawn.
std::string draw_plots(const OutputFolder& out, const SweepOptions& o, bool goal_poses) {
  if (o.plot_script.empty()) return "";
  std::string error;
  try {
    // Paths that python3 or the script could read as options ("-x") are given as "./-x".
    const ChildStatus st = run_child({o.python, path_argument(o.plot_script), path_argument(out.path())});
    if (!st.ok()) error = o.python + " " + o.plot_script + ": " + st.describe();
  } catch (const std::exception& e) {
    error = e.what();
  }
  // Fig. 5 is a rendering of the MJCF model in the two goal poses (OSMesa), whatever the world; a
  // failed render does not cost the plots.
  if (goal_poses) try {
      render_goal_poses({load_scenario(o.models_dir + "/pinch.yaml"), load_scenario(o.models_dir + "/wrap.yaml")},
                        out.path() + "/fig5.png", 640, 480);
    } catch (const std::exception& e) {
      error += (error.empty() ? "" : "; ") + std::string("Fig. 5: ") + e.what();
    }
  return error;
}

}  // namespace

void finish_folder(OutputFolder& out, const SweepOptions& o, bool goal_poses) {
  const std::string plot_error = draw_plots(out, o, goal_poses);
  out.commit();
  if (!plot_error.empty())
    throw std::runtime_error("the plots were not drawn (" + plot_error + "); the CSV and Markdown are complete in " +
                             out.target() + " (--no-plot skips the plots)");
}

}  // namespace knuckle
