"""Session setup: the surface cache lives in a temporary folder, never the user's."""

from __future__ import annotations

import os
import tempfile

# Set before prp3 runs anything, and inherited by the examples' subprocesses.
os.environ.setdefault("PRP3_CACHE_DIR", tempfile.mkdtemp(prefix="prp3-test-cache-"))
