import os
import pathlib
from typing import Any, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

class Study:
    directory: pathlib.Path
    manifest: Optional[Dict[str, Any]]
    summary: Optional[Dict[str, Any]]
    rows: List[Dict[str, Any]]
    mmd: List[Dict[str, Any]]
    runs: Dict[str, pathlib.Path]
    @property
    def keys(self) -> List[str]: ...
    def row(self, key: str) -> Dict[str, Any]: ...
    def episode(self, key: str) -> List[Dict[str, Any]]: ...
    def paths(self, key: str) -> Dict[str, npt.NDArray[np.float64]]: ...
    def rows_frame(self) -> Any:
        """pandas.DataFrame (pandas is optional)."""
    def mmd_frame(self) -> Any: ...

def load(directory: Union[str, os.PathLike]) -> Study: ...
