"""Writes tests/torch/fixtures: a small sampler file and the proposals the Python backend
(simpnet.neural.TorchSampler) gives for fixed inputs, with dropout off and on (seeded). The
libtorch test (test_torch_sampler.cpp) must reproduce them.

    PYTHONPATH=<dev overlay> .venv/bin/python tests/torch/make_fixtures.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch
from torch import Tensor, nn

from simpnet import neural


class SmallSampler(nn.Module):
    """SIMPNet-shaped, tiny: per-node MLP with dropout, obstacle MLP, (sin, cos) head, atan2,
    z-score buffers inside."""

    def __init__(self, dof: int = 6, features: int = 16, n_obs: int = 4, width: int = 16):
        super().__init__()
        self.dof = dof
        self.register_buffer("mean", torch.linspace(-0.5, 0.5, features))
        self.register_buffer("std", torch.linspace(0.5, 1.5, features))
        self.node = nn.Sequential(nn.Linear(features, width), nn.PReLU(), nn.Dropout(0.5))
        self.obstacles = nn.Sequential(nn.Linear(n_obs * 6, 32), nn.PReLU(), nn.Dropout(0.5))
        self.body = nn.Sequential(nn.Linear(dof * width + 32 + 2 * dof, 32), nn.PReLU(), nn.Dropout(0.5))
        self.head = nn.Linear(32, 2 * dof)

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        b = q.size(0)
        x = (node_features - self.mean) / self.std
        v = self.node(x).reshape(b, -1)
        o = self.obstacles((obstacles * obstacle_mask.unsqueeze(-1).to(obstacles.dtype)).reshape(b, -1))
        h = self.body(torch.cat([v, o, torch.sin(q), torch.cos(q_target)], dim=1))
        sc = self.head(h).reshape(b, self.dof, 2)
        return torch.atan2(sc[:, :, 0], sc[:, :, 1])


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(0)
    model = out / "small_sampler.pt"
    neural.save_sampler(SmallSampler(), model, neural.SamplerMetadata(
        planner="simpnet", feature_kind="full", dof=6, robot="ur5e", obstacle_encoder="concat",
        max_obstacles=4))
    rng = np.random.default_rng(0)
    lines = []
    for case, (dropout, batch, seed) in enumerate([(0, 1, 1), (0, 3, 2), (1, 1, 7), (1, 4, 2**63 + 5)]):
        sampler = neural.TorchSampler(model, dropout=bool(dropout))
        nf = rng.normal(size=(batch, 6, 16)).astype(np.float32)
        q = rng.uniform(-3, 3, (batch, 6)).astype(np.float32)
        qt = rng.uniform(-3, 3, (batch, 6)).astype(np.float32)
        boxes = rng.uniform(0, 1, (batch, 4, 6)).astype(np.float32)
        mask = np.zeros((batch, 4), bool)
        mask[:, :3] = True
        boxes[~mask] = 0
        proposals = sampler(nf, q, qt, boxes, mask, seed)
        lines.append(f"case {dropout} {seed} {batch} 6 16 4")
        for a in (nf, q, qt, boxes, mask.astype(np.float32), proposals):
            lines.append(" ".join(np.format_float_positional(np.float32(v), unique=True) for v in a.ravel()))
    (out / "proposals.txt").write_text("\n".join(lines) + "\n")
    print(f"wrote {model} and {out / 'proposals.txt'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent / "fixtures")
