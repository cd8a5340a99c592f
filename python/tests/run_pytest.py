"""ctest driver of one pytest file: exit code 77 (ctest SKIP_RETURN_CODE) with a clear message when
pytest or numpy is missing (Debian python3-pytest / python3-numpy); otherwise pytest's exit code."""
import sys

try:
    import numpy  # noqa: F401
    import pytest
except ImportError as e:
    print(f"SKIPPED: {e.name} is not installed for {sys.executable} (Debian python3-pytest, python3-numpy)")
    sys.exit(77)

sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", "-W", "ignore::snaprom.SnapromWarning",
                      "--rootdir", __file__.rsplit("/", 1)[0]] + sys.argv[1:]))
