#pragma once

namespace sh::lab {

// The paper's tracking curve and the 3D PCK AUC run over these thresholds (mm).
constexpr int kLowMm = 20;
constexpr int kHighMm = 50;

}  // namespace sh::lab
