"""Type stubs of relay's native module (the Python layer in ``relay`` wraps it)."""

from typing import List, Optional, Tuple

__version__: str

class Mission:
    """A solved mission: the resolved scenario and its solution."""

    @property
    def mission_time_s(self) -> float: ...
    def bodies(self) -> List[str]: ...
    def sample(self, body: str, times_s: List[float]) -> List[float]: ...
    def script(self) -> str: ...
    def write_oem(self, dir: str, step_s: float) -> List[str]: ...
    def write_czml(self, path: str, step_s: Optional[float] = None) -> None: ...

def check(
    text: Optional[str] = None,
    path: Optional[str] = None,
    overrides: List[Tuple[str, str]] = ...,
) -> Tuple[str, str, bool]: ...
def run(
    text: Optional[str] = None,
    path: Optional[str] = None,
    overrides: List[Tuple[str, str]] = ...,
    samples: Optional[int] = ...,
    seed: int = ...,
    shard: Optional[Tuple[int, int]] = ...,
) -> Tuple[str, str, int, Optional[Mission]]: ...
def merge_monte_carlo(shards: List[str]) -> str: ...
def sweep(
    op: str,
    vary: str,
    start: float,
    stop: float,
    step: float,
    text: Optional[str] = None,
    path: Optional[str] = None,
    overrides: List[Tuple[str, str]] = ...,
) -> str: ...
def test(
    paths: List[str],
    bless: bool = ...,
    rtol: Optional[float] = ...,
    atol: Optional[float] = ...,
    filter: Optional[str] = ...,
    jobs: int = ...,
) -> str: ...
