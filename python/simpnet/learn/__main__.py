"""``python -m simpnet.learn [train options]`` or ``python -m simpnet.learn export CKPT OUT``;
also ``torchrun ... -m simpnet.learn --config FILE``."""

import sys

from simpnet.learn.export import main as export_main
from simpnet.learn.train import main as train_main

if len(sys.argv) > 1 and sys.argv[1] == "export":
    raise SystemExit(export_main(sys.argv[2:]))
raise SystemExit(train_main(sys.argv[1:]))
