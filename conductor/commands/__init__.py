"""One module per `i3sa` subcommand; each exposes `add_parser(subparsers)` that sets `func` on its parser."""
