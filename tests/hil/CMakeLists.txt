# hil/ tests. Label sim: seconds of simulated time, release only.

# `icub-sil balance` through its library function: summary, CSV, determinism, option errors, the
# plot (skipped without python3 + matplotlib).
icub_add_test(balance_command_test SOURCES balance_command_test.cpp
              DEPS icub_hil_balance_command LABELS sim)
