"""`python -m robot urdf [--out FILE]`: print or write the reconstructed robot's URDF."""
import argparse
import sys
from pathlib import Path

from .model import paper_robot
from .urdf import to_urdf


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m robot")
    sub = parser.add_subparsers(dest="command", required=True)
    u = sub.add_parser("urdf", help="print the URDF of the reconstructed robot")
    u.add_argument("--out", type=Path, help="write to FILE instead of printing")
    args = parser.parse_args(argv)
    text = to_urdf(paper_robot())
    if args.out:
        args.out.write_text(text, encoding="utf-8")
        print(f"wrote {args.out}")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
