"""Write docs/results.md from the two evaluations it reports, listing the commands that made
them: the paper suite with the default sampler backend (auto: every shipped model has its
native engine file), and its neural variants again on the TorchScript sampler, side by side.

    python scripts/results_doc.py          # after the two commands in COMMANDS
"""
from simpnet import eval as ev

COMMANDS = [
    "simpnet eval --suite paper --workers 2 --out results --no-progress --no-resume",
    "simpnet eval --suite paper --planner simpnet --planner simpnet-relaxedfk --planner mpnet "
    "--planner kg-planner --planner simpnet-hybrid --sampler-backend torchscript --workers 2 "
    "--out results/torchscript --no-progress --no-resume",
    "python scripts/results_doc.py",
]

if __name__ == "__main__":
    print(ev.write_results_doc(["results/paper", "results/torchscript/paper"], "docs/results.md",
                               command=COMMANDS))
