"""Type stubs of the relay package."""

import os
from typing import Any, Dict, List, Optional, Sequence, Union, overload

import numpy as np

__version__: str

Source = Union[str, "os.PathLike[str]"]

class Diagnostic:
    code: str
    severity: str
    message: str
    help: Optional[str]
    file: Optional[str]
    span: Optional[tuple]
    line: Optional[int]
    column: Optional[int]

class RelayError(Exception):
    rendered: str
    diagnostics: List[Diagnostic]
    def __init__(self, rendered: str, diagnostics: Sequence[Diagnostic] = ...) -> None: ...

class Result:
    warnings: List[Diagnostic]
    @property
    def events(self) -> List[Dict[str, Any]]: ...
    @property
    def stations(self) -> List[Dict[str, Any]]: ...
    @property
    def payloads(self) -> List[Dict[str, Any]]: ...
    @property
    def costs(self) -> List[Dict[str, Any]]: ...
    @property
    def convergence(self) -> List[Dict[str, Any]]: ...
    @property
    def drift(self) -> Optional[List[Dict[str, Any]]]: ...
    @property
    def optimization(self) -> Optional[Dict[str, Any]]: ...
    @property
    def dispersion(self) -> Optional[Dict[str, Any]]: ...
    @property
    def mission_time_s(self) -> float: ...
    @property
    def data(self) -> Dict[str, Any]: ...
    @property
    def bodies(self) -> List[str]: ...
    @property
    def script(self) -> str: ...
    def sample(self, body: str, times_s: Sequence[float]) -> np.ndarray: ...
    def write_oem(self, folder: Source, step_s: float = ...) -> List[str]: ...
    def write_czml(self, path: Source, step_s: Optional[float] = None) -> None: ...
    @overload
    def to_pandas(self, table: None = ...) -> Dict[str, Any]: ...
    @overload
    def to_pandas(self, table: str) -> Any: ...

def check(text_or_path: Source, **overrides: Any) -> List[Diagnostic]: ...
def run(
    text_or_path: Source,
    samples: Optional[int] = ...,
    seed: int = ...,
    shard: Optional[Sequence[int]] = ...,
    **overrides: Any,
) -> Result: ...
def merge_monte_carlo(shards: Sequence[Result]) -> Dict[str, Any]: ...
def sweep(
    text_or_path: Source,
    op: str,
    vary: str = ...,
    start: float = ...,
    stop: float = ...,
    step: float = ...,
    **overrides: Any,
) -> List[Dict[str, Any]]: ...
def optimize(text_or_path: Source, objective: str = ..., **settings: Any) -> Result: ...
def test(
    *paths: Source,
    bless: bool = ...,
    rtol: Optional[float] = ...,
    atol: Optional[float] = ...,
    filter: Optional[str] = ...,
    jobs: int = ...,
) -> List[Dict[str, Any]]: ...
