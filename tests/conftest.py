import sys
from pathlib import Path

# make tests/paper.py importable as `paper`
sys.path.insert(0, str(Path(__file__).resolve().parent))
