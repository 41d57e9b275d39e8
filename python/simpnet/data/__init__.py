"""The oracle data set: collection (``simpnet collect``), sharded storage and loading."""

from simpnet.data.collect import CollectConfig, OracleConfig, collect, plan_shards
from simpnet.data.shards import DatasetPaths, iter_paths, load_manifest, read_shard

__all__ = ["CollectConfig", "DatasetPaths", "OracleConfig", "collect", "iter_paths",
           "load_manifest", "plan_shards", "read_shard"]
