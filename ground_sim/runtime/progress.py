"""
A status line for long commands (the bring-up, a campaign): rewritten in place with carriage
returns on a terminal, one line per update otherwise (CI logs, pipes, files). Pure Python.
"""


class ProgressLine:
    """
    A status line: rewritten in place on a terminal, one line per update otherwise.

    Parameters
    ----------
    stream : file
        Text stream; ``stream.isatty()`` decides the form.

    """

    def __init__(self, stream):
        self.stream = stream
        try:
            self.tty = bool(stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self._open = False
        self._width = 0

    def write(self, text):
        """Show ``text`` (carriage return and padding on a terminal, else a new line)."""
        if self.tty:
            pad = max(self._width - len(text), 0)
            self.stream.write('\r' + text + ' ' * pad)
            self._width = len(text)
            self._open = True
        else:
            self.stream.write(text + '\n')
        self.stream.flush()

    def end(self):
        """End the line on a terminal (nothing otherwise)."""
        if self._open:
            self.stream.write('\n')
            self.stream.flush()
            self._open = False
