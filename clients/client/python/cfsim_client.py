"""cfsim_client: the distributed Env of libcfsim-client (kept under its first name).

The binding lives in the cfsim package (clients/python/cfsim/client.py); this module makes it
importable as before, with clients/client/python on sys.path.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from cfsim.client import *  # noqa: E402,F401,F403
from cfsim.client import CfsimError, Env  # noqa: E402,F401
