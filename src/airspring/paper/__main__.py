"""``python -m airspring.paper``: re-identify the paper's rig and rewrite the two preset files."""

from .identified import main

main()
