"""What the hil plot scripts (plot_balance.py, plot_push_recovery.py, plot_push_sweep.py) share:
matplotlib on the Agg backend or exit status 3 (icub-sil then warns and skips the plot), and a
one-line error with exit status 1 for anything else.
"""
import sys


def pyplot(script):
    """matplotlib.pyplot (Agg); exits 3 when matplotlib or numpy is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy  # noqa: F401  (the scripts use it; missing is the same case)
    except ImportError as e:  # icub-sil turns this into a warning
        print(f"{script}: {e}", file=sys.stderr)
        sys.exit(3)
    return plt


def run(main, script):
    """sys.exit(main(sys.argv)), any exception as a one-line error and exit status 1."""
    try:
        sys.exit(main(sys.argv))
    except Exception as e:  # a clear one-line message for icub-sil's error
        print(f"{script}: error: {e}", file=sys.stderr)
        sys.exit(1)
