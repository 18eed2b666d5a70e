"""``python -m raildyn``: the command line, as the ``raildyn`` console script."""

from raildyn.cli import app

if __name__ == "__main__":
    app(prog_name="raildyn")
