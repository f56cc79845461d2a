"""Command-line interface."""


def main(argv=None):
    """Run the CLI."""
    print('hello')
