"""Start the GMDS viewer: ``python run_app.py [--source A] [--target B] [--seeds S:T] [--mask FILE]
[--session FILE] [--run] [--screenshot PNG] [--quit-when-done]`` (``--help`` for all options)."""

import sys

from app.main import main

if __name__ == "__main__":
    sys.exit(main())
