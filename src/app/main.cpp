#include <cstdio>
#include <exception>

#include "app/commands.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"stereohand: real-time 3D hand tracking from a passive stereo camera"};
  app.require_subcommand(1);
  sh::app::add_run(app);
  sh::app::add_demo(app);
  sh::app::add_stereo(app);
  sh::app::add_eval_stereo(app);
  sh::app::add_synth_sheet(app);
#ifdef STEREOHAND_HAVE_STB
  sh::app::add_synth(app);
  sh::app::add_eval_hand_stereo(app);
  sh::app::add_eval_seg(app);
  sh::app::add_seg_figure(app);
  sh::app::add_eval_track(app);
  sh::app::add_track_plot(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const sh::Error& e) {
    std::fprintf(stderr, "stereohand: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereohand: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
