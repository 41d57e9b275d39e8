"""Learning: node features, the four sampler networks, data sets, training, TorchScript export.

Entry points (see each one's docstring)::

    from simpnet.learn import train, export
    result = train("configs/simpnet-simple.toml")          # -> TrainResult
    export(result.best_checkpoint, "models/simpnet.pt")    # -> Path of the sampler file

From a shell, one process or under torchrun (the ``simpnet`` command, ``simpnet.cli``)::

    simpnet train configs/simpnet-simple.toml [--smoke] [--out-dir D] [--device cpu]
    torchrun --standalone --nproc_per_node=N -m simpnet.cli train configs/simpnet-simple.toml
    simpnet export runs/simpnet-simple/best.pt models/simpnet.pt
"""

from simpnet.learn.config import Config, DataConfig, ModelConfig, TrainConfig
from simpnet.learn.dataset import load_dataset, make_synthetic_dataset
from simpnet.learn.features import node_features_batch, reference_node_features
from simpnet.learn.models import build_model, parameter_count
from simpnet.learn.train import TrainResult, load_checkpoint, train
from simpnet.learn.export import export, read_metadata

__all__ = [
    "Config",
    "DataConfig",
    "ModelConfig",
    "TrainConfig",
    "TrainResult",
    "build_model",
    "export",
    "load_checkpoint",
    "load_dataset",
    "make_synthetic_dataset",
    "node_features_batch",
    "parameter_count",
    "read_metadata",
    "reference_node_features",
    "train",
]
