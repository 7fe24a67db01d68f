"""PyTorch datasets, fault-classifier models and training on gearbox-datagen recordings."""
import argparse
import textwrap


def parser(prog: str, doc: str, exit_codes: str) -> argparse.ArgumentParser:
    """The command's parser, its help from the module ``doc``: the first paragraph (which ends with ``::``
    before the example commands) as the description, the examples and ``exit_codes`` as the epilog."""
    head, rest = doc.split("::", 1)
    examples = textwrap.indent(textwrap.dedent(rest.split("\n\n")[1]), "  ")
    return argparse.ArgumentParser(prog=prog, description=head.replace("``", "`") + ".",
                                   epilog=f"examples:\n{examples}\n\nexit codes: {exit_codes}",
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
