"""Test helpers importable from every test folder (pytest pythonpath = tests)."""
