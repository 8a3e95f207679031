#pragma once
#include <string>
#include <vector>

#include "skin/skin_model.hpp"
#include "track/hand_model.hpp"

namespace sh {

// What a board learns once per user and scene: the scene's skin model and the user's hand
// (size and proportions; the handedness is found at every start).
struct UserProfile {
  SkinModel skin;
  track::HandShape hand;
};

// A small versioned file with a checksum; load_profile() throws sh::Error naming what is
// wrong (missing, not a profile, another version, wrong size, corrupt, values out of range).
void save_profile(const std::string& path, const UserProfile& profile);
UserProfile load_profile(const std::string& path);
// The file's bytes, and back; `path` names the file in messages.
std::vector<unsigned char> profile_bytes(const UserProfile& profile);
UserProfile profile_from_bytes(const std::vector<unsigned char>& bytes, const std::string& path);

// One line: the hand's size and proportions as the tracker measures them (mm).
std::string describe_hand(const track::HandShape& hand);

}  // namespace sh
