"""`nava3 tree show`: the NavA3 tree (or a subtree) as text, DOT, PNG/SVG or Groot2 XML."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nava3_bt.errors import UserError
from nava3_bt.visualisation.tree_catalogue import TREES, build_tree

FORMATS = ("unicode", "ascii", "dot", "svg", "png", "btcpp-xml")


def add_tree_command(subparsers: argparse._SubParsersAction) -> None:
    tree = subparsers.add_parser(
        "tree",
        help="draw the behaviour tree (text, Graphviz, Groot2 XML)",
        description="Draw the NavA3 behaviour tree without running it.",
    )
    actions = tree.add_subparsers(dest="tree_action", metavar="show", required=True)
    show = actions.add_parser(
        "show",
        help="the static tree with each node's doc line and blackboard keys",
        description="Print or write the static tree: every node with its kind (Sequence/Selector with"
        " their memory flag, decorators, leaves), its doc line and the blackboard keys it reads and"
        " writes. `dot` is Graphviz source; `png`/`svg` render it with Graphviz's dot (apt-get"
        " install graphviz); `btcpp-xml` is BehaviorTree.CPP v4 XML with a TreeNodesModel, which"
        " Groot2 opens.",
    )
    show.add_argument(
        "--tree", default="nava3", choices=list(TREES), help="which tree (default nava3)"
    )
    show.add_argument(
        "--format", default="unicode", choices=FORMATS, help="output format (default unicode)"
    )
    show.add_argument(
        "--out", type=Path, default=None, metavar="FILE", help="write here instead of stdout"
    )
    show.add_argument(
        "--brief", action="store_true", help="text formats: names only, no docs or keys"
    )
    show.set_defaults(handler=tree_show)


def tree_show(args: argparse.Namespace) -> int:
    from nava3_bt.visualisation.tree_export import btcpp_xml, dot_source, render_graphviz
    from nava3_bt.visualisation.tree_text import render

    root = build_tree(args.tree)
    if args.format in ("unicode", "ascii"):
        output: str | bytes = (
            render(root, ascii_only=args.format == "ascii", details=not args.brief) + "\n"
        )
    elif args.format == "dot":
        output = dot_source(root)
    elif args.format == "btcpp-xml":
        output = btcpp_xml(root, tree_id="NavA3" if args.tree == "nava3" else args.tree)
    else:
        if args.out is None:
            raise UserError(f"--format {args.format} is binary: give --out FILE")
        output = render_graphviz(dot_source(root), args.format)
    if args.out is None:
        sys.stdout.write(output if isinstance(output, str) else output.decode())
        return 0
    try:
        if isinstance(output, bytes):
            args.out.write_bytes(output)
        else:
            args.out.write_text(output, encoding="utf-8")
    except OSError as error:
        raise UserError(f"cannot write {args.out}: {error.strerror or error}") from None
    print(f"wrote {args.out} ({args.format})", file=sys.stderr)
    return 0
