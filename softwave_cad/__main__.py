"""``python -m softwave_cad ...``: the same command line as ``softwave-cad``."""

from .cli import main

if __name__ == "__main__":
    main()
