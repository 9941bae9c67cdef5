"""python -m peel_ros.cli == peel."""
import sys

from peel_ros.cli import main

sys.exit(main())
