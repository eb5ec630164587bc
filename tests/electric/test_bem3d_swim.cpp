// The compressed step of the 3-D model along a swim of 100 steps at 20 Hz against the dense step
// solver (label validation: about a minute alone, several under load).
#include "bem3d_swim.h"

namespace efish {
namespace {

TEST(Bem3dModel, CompressedStepFollowsTheDenseSolveAlongA100StepSwim) {
  SwimAgainstTheDenseStep(100);
}

}  // namespace
}  // namespace efish
