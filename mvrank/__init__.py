"""The ``mvrank`` console command (see ``mvrank --help``)."""
