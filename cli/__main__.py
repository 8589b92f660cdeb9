"""``python -m spinmodel.cli``."""

from .main import main

main()
