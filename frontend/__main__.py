"""``python -m frontend [--api URL] [--port P]``: the RudderLab dashboard (viser)."""

from __future__ import annotations

import argparse
import threading

from frontend.app import Dashboard


def main() -> None:
    parser = argparse.ArgumentParser(description="RudderLab dashboard")
    parser.add_argument("--api", default="http://127.0.0.1:8000", help="backend base URL")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8080)
    args = parser.parse_args()
    dash = Dashboard(args.api, host=args.host, port=args.port)
    print(f"RudderLab dashboard: http://{args.host}:{dash.port}  (backend {args.api})", flush=True)
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        dash.stop()


if __name__ == "__main__":
    main()
