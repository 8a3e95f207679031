// stereohand: the product. The main job and the stereo core; the research tools are in
// stereohand-lab.
#include <csignal>

#include "app/commands.hpp"
#include "app/options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"stereohand: real-time 3D hand tracking from a passive stereo camera"};
  app.require_subcommand(1);
  sh::app::add_run(app);
  sh::app::add_train(app);
  sh::app::add_demo(app);
  sh::app::add_stereo(app);
  sh::app::add_link_commands(app);
  sh::app::add_cameras(app);
  // A reader that goes away (a closed pipe, a UDP port) is the link's failure to report,
  // not a reason to die.
  std::signal(SIGPIPE, SIG_IGN);
  return sh::app::run_cli(app, argc, argv, "stereohand");
}
