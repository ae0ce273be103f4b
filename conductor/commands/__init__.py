"""One module per `i3sa` subcommand; each exposes `add_parser(subparsers)` that sets `func` on its parser."""

SESSION_HELP = "session id, unique prefix (dashes optional), or `latest` (the newest session with trials)"
