// stereohand-lab: the host-side research tools (synthetic data, evaluations, figures).
#include "app/options.hpp"
#include "lab/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"stereohand-lab: synthetic sequences, evaluations and figures for stereohand"};
  app.require_subcommand(1);
  sh::lab::add_synth(app);
  sh::lab::add_synth_sheet(app);
  sh::lab::add_eval_stereo(app);
  sh::lab::add_eval_hand_stereo(app);
  sh::lab::add_eval_seg(app);
  sh::lab::add_seg_figure(app);
  sh::lab::add_eval_track(app);
  sh::lab::add_track_plot(app);
#if defined(STEREOHAND_LAB_CALIBRATE)
  sh::lab::add_calibrate(app);
#endif
  return sh::app::run_cli(app, argc, argv, "stereohand-lab");
}
