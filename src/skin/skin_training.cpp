#include "skin/skin_training.hpp"

#include "core/error.hpp"
#include "skin/background_gmm.hpp"

namespace sh {

SkinModel train_skin_model(StereoSource& source, int frames, const std::string& name,
                           const ForegroundObserver& on_foreground) {
  BackgroundGmm gmm(source.width(), source.height());
  SkinTrainer trainer;
  ImageU8 foreground(source.width(), source.height());
  for (int n = 0; n < frames; ++n) {
    const StereoFrame* f = source.next();
    if (!f) break;
    gmm.apply(f->left, foreground);
    if (gmm.frames_seen() <= 1) continue;  // the first frame is all new
    trainer.add(f->left, foreground);
    if (on_foreground) on_foreground(*f, foreground);
  }
  if (trainer.hand_pixels() == 0) throw Error(name + " shows no moving hand");
  return trainer.model();
}

}  // namespace sh
