"""Validation studies, reports and the command line (``python -m validation``)."""
