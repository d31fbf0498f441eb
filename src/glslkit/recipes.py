"""Worked examples, each a whole program that the test suite runs (tests/test_docs.py).

.. include:: ../../docs/recipes.md
"""

__docformat__ = "restructuredtext"  # for the include; the recipes themselves are Markdown
