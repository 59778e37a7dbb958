// The randomized scene family of the simulator (issue 8, section 5): a
// scenario with --family=random_street gives the ranges, its seed draws one
// explicit scene from them, so that every seed is a different street that
// nobody tuned the perception to (docs/simulator.md, "The random street
// family"):
//   - a straight street of random heading, building rows of random facade
//     distance, heights and gaps on each side (or none);
//   - the rig: a tripod, a parked car or a moving car (stops once, sometimes),
//     the LiDAR 0.8-2.2 m up (on a car: on the roof from 1.7 m, else on the
//     front bumper), the turn's direction and seam at random;
//   - 0-3 double-deckers whose near face is 1.2-10 m from the sensor, each
//     parked at a stop, overtaking, being overtaken, oncoming or stopping and
//     going, placed so that it is beside the sensor at a random time;
//   - occluders between the sensor and a bus (pedestrian, pole, car, van),
//     box trucks and vans as distractors, cars, pedestrians and poles;
//   - the first epoch at a random time of the week (another sky).
// Every value is rounded to 0.01 (metres, seconds, m/s), so that the drawn
// scene written as flags (ScenarioOptions::ToFlags) reads back to the same
// scene; the draw is checked with Scene::CheckPlacement (nothing overlaps at
// any time) and retried where a placement fails.
#pragma once

#include "apps/sim/scenario.h"
#include "core/status.h"

namespace skygraph::sim {

// The scene drawn from options.family with options.seed (the same seed gives
// the same scene); options without a family are returned as they are. The
// drawn scene keeps every setting of the file that is not part of the scene
// (satellites, signal and clock models, LiDAR resolution and rate, duration),
// has no family, and is named <name>_<seed>.
Result<ScenarioOptions> DrawScenario(const ScenarioOptions& options);

}  // namespace skygraph::sim
