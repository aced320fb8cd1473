# Controller tests (control/). Labels: unit (also under ASan).
find_package(Python3 COMPONENTS Interpreter)

# The QP solver: hand-checked problems, >= 10,000 problems against cvxopt (qp_cvxopt_check.py,
# run once by the test; skipped when the interpreter cannot import numpy and cvxopt), warm start,
# no heap.
icub_add_test(qp_solver_test SOURCES qp_solver_test.cpp DEPS icub_control LABELS unit)
target_compile_definitions(qp_solver_test PRIVATE
  ICUB_QP_CVXOPT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/qp_cvxopt_check.py")
if(Python3_Interpreter_FOUND)
  target_compile_definitions(qp_solver_test PRIVATE ICUB_PYTHON3="${Python3_EXECUTABLE}")
endif()
