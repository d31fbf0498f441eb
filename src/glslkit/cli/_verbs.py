"""Every verb, gathered for the parser in __init__."""

from ._common import UsageProblem
from ._draw import capture, render, watch
from ._inspect import check, info, layout
from ._run import bench, demo

__all__ = ["UsageProblem", "bench", "capture", "check", "demo", "info", "layout", "render", "watch"]
