#pragma once
// A recording's State messages as the CSV table `rotorlab record` writes, so that everything that
// reads a recorded run (rotorlab plot, rotorlab identify, rotorlab replay) reads MCAP as well.
// Not realtime-safe.

#include <string>

#include "rotorlab/mcap/mcap.hpp"

namespace rotorlab::mcap {

/// The messages of the channel /<rig>/state (the first rig's if `rig` is empty) as CSV:
/// t[s],cycle,y_NAME…,r_NAME…,u_NAME…,controller, and y_true_NAME… when the file has
/// /<rig>/true_output (an experiment's run.mcap). NAME with its unit, from the channel's metadata
/// "outputs" and "inputs" ("az[rad],el[rad]"; y0, u0, … without). Numbers as %.17g: the doubles
/// of the messages exactly. @throws std::runtime_error when there is no State channel or a
/// message is not the JSON rotorlab writes.
std::string StateCsv(const File& file, const std::string& rig = "");

}  // namespace rotorlab::mcap
