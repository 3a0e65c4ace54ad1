"""swarmkit: model-based learning of transparent swarm behaviours.

A reproduction (and extension) of Coppola, Guo, Gill & de Croon (2020), "A model-based framework for
learning transparent swarm behaviors". The package holds the case studies (:mod:`swarmkit.cases`), a
compiled batched simulator (:mod:`swarmkit.sim`), Parquet datasets (:mod:`swarmkit.data`) and the
framework itself (Model 1, Model 2, PageRank optimisation, verification).
"""

from swarmkit.errors import SwarmkitError

__all__ = ["SwarmkitError", "__version__"]
__version__ = "0.1.0"
