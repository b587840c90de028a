"""The ``parvo`` command.

    parvo demo [-o demo.png] [--size 640x480]

Mistakes on the command line print one line saying what was wrong and exit with status 2.
"""

import argparse
import sys
import time
from pathlib import Path

__all__ = ["main"]


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 640x480, got {text!r}")
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise argparse.ArgumentTypeError(f"width and height must be 1 to 16384, got {text!r}")
    return w, h


def _parser():
    from . import __version__

    p = argparse.ArgumentParser(prog="parvo", description="The OpenGL pipeline in Python.")
    p.add_argument("--version", action="version", version=f"parvo {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    d = sub.add_parser("demo", help="render the embedded demo scene to a PNG")
    d.add_argument("-o", "--output", default="demo.png", help="PNG to write (default demo.png)")
    d.add_argument("--size", type=_size, default=(640, 480), metavar="WxH",
                   help="image size (default 640x480)")
    return p


def _demo(args):
    out = Path(args.output)
    if out.suffix.lower() != ".png":
        raise SystemExit(_fail(f"output must be a .png file, got {str(out)!r}"))
    if not out.parent.exists():
        raise SystemExit(_fail(f"output folder {str(out.parent)!r} does not exist"))
    from .demo import render_demo

    t0 = time.perf_counter()
    fb = render_demo(*args.size)
    tmp = out.with_name(out.name + ".part")
    # Write beside the target, then rename: a failed save never leaves half a PNG.
    from PIL import Image

    Image.fromarray(fb.to_array(), "RGBA").save(tmp, format="PNG")
    tmp.replace(out)
    print(f"wrote {out} ({fb.width}x{fb.height}) in {time.perf_counter() - t0:.2f} s")
    return 0


def _fail(message):
    print(f"parvo: error: {message}", file=sys.stderr)
    return 2


def main(argv=None):
    args = _parser().parse_args(argv)
    if args.command is None:
        _parser().print_help()
        return 2
    from .errors import ParvoError

    try:
        return _demo(args)
    except ParvoError as e:
        return _fail(str(e))
    except OSError as e:
        return _fail(f"cannot write {args.output!r}: {e.strerror or e}")


if __name__ == "__main__":
    sys.exit(main())
