"""cantools must load a DBC without any warning or log output."""
import io
import logging
import sys
import warnings

warnings.simplefilter("error")
log = io.StringIO()
handler = logging.StreamHandler(log)
logging.getLogger().addHandler(handler)
logging.getLogger().setLevel(logging.DEBUG)

import cantools  # noqa: E402  (after the warning filter, so import-time warnings count too)

path = sys.argv[1]
db = cantools.database.load_file(path)  # strict: overlapping or oversized signals raise
out = log.getvalue()
if out:
    print(f"cantools logged while loading {path}:\n{out}")
    sys.exit(1)
print(f"{path}: {len(db.messages)} messages, "
      f"{sum(len(m.signals) for m in db.messages)} signals, no warning")
