// SIGINT and SIGTERM ask the runner to stop: the handlers (sigaction) only set a lock-free
// atomic, which is async-signal-safe; the loop polls stop_requested() once per tick and runs its
// safe stop itself, outside the handler.
//
// Each handler runs once per signal (SA_RESETHAND): it restores the default action as it runs,
// so a second SIGINT (Ctrl-C twice) or a second SIGTERM kills a process that is stuck and never
// polls the flag. A SIGINT followed by a SIGTERM only sets the flag twice. SA_RESTART: system
// calls the signal interrupts resume (the schedule's sleep resumes on EINTR itself).
#pragma once

namespace icub::hil {

// Installs both handlers (again after a signal, to re-arm them). Throws std::runtime_error
// naming the call when sigaction fails.
void install_stop_handlers();

bool stop_requested() noexcept;
// The first stop signal received (SIGINT or SIGTERM), 0 before one.
int stop_signal() noexcept;

// Forgets the request (tests; the handlers are not re-armed: install them again).
void reset_stop_request() noexcept;

}  // namespace icub::hil
