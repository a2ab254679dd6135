"""Kills its own interpreter at import."""

import os

os._exit(3)
