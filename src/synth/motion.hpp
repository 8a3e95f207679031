#pragma once
#include <cstdint>
#include <string>

#include "synth/hand.hpp"

namespace sh::synth {

// STB's two pose sets and the skin-model training sequence (a waving open hand).
enum class Motion { counting, random, training };
Motion parse_motion(const std::string& name);  // "counting" or "random"; throws sh::Error
std::string to_string(Motion m);

// Pose at any frame, a pure function of (motion, seed, frame), smooth at 30 fps:
// key poses on a fixed beat, blended smoothly, within the joint limits.
class PoseSequence {
 public:
  // Right hands get the mirror image of the left hand's motion.
  PoseSequence(Motion motion, std::uint64_t seed, Handedness side) : motion_(motion), seed_(seed), side_(side) {}
  HandPose at(int frame) const;

 private:
  HandPose counting(int frame) const;
  HandPose random(int frame) const;
  HandPose training(int frame) const;
  HandPose random_key(int k) const;

  Motion motion_;
  std::uint64_t seed_;
  Handedness side_;
};

}  // namespace sh::synth
