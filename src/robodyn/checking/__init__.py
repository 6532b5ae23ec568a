"""Exercise checking."""
from .compare import Feedback, compare

__all__ = ["Feedback", "compare"]
