"""Small statistics shared by the validation scripts. Standard library only."""
import math


def mean_sd(xs):
    """Mean and sample standard deviation of the finite values of xs (nan where undefined)."""
    xs = [x for x in xs if x == x]
    if not xs:
        return float("nan"), float("nan")
    m = sum(xs) / len(xs)
    return m, (math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else float("nan"))
