#pragma once
// The RT-path counters of rotorlab-preflight: this object file defines malloc, free and their
// family and the pthread lock, semaphore and condition-wait entry points for the whole process
// (a program's own definitions come before libc's), and counts the calls a thread makes between
// Arm() and Disarm() on that thread; every other call passes straight to glibc. Linked into the
// preflight executable only, never into rotorlabd or the CLI. Arm and Disarm are realtime-safe.

#include "rotorlab/preflight/preflight.hpp"

namespace rotorlab::preflight {

void ArmRtPathGuard() noexcept;
GuardCounts DisarmRtPathGuard() noexcept;
/// The hooks for preflight::Run.
GuardHooks RtPathGuardHooks() noexcept;

}  // namespace rotorlab::preflight
