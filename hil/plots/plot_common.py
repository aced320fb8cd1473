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


def read_log(argv, usage, script):
    """(the CSV log of argv[1] as a numpy record array, argv[2]); (None, None) with the usage or
    a message on stderr when the arguments are wrong or the log has fewer than 2 rows."""
    import numpy as np

    if len(argv) != 3:
        print(usage, file=sys.stderr)
        return None, None
    d = np.genfromtxt(argv[1], delimiter=",", names=True)
    if d.size < 2:
        print(f"{script}: {argv[1]}: fewer than 2 rows", file=sys.stderr)
        return None, None
    return d, argv[2]


def run(main, script):
    """sys.exit(main(sys.argv)), any exception as a one-line error and exit status 1."""
    try:
        sys.exit(main(sys.argv))
    except Exception as e:  # a clear one-line message for icub-sil's error
        print(f"{script}: error: {e}", file=sys.stderr)
        sys.exit(1)
