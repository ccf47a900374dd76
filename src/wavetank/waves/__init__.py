"""Wave theory and wavemaker motion: solitary waves (first order, Grimshaw's third order,
the exact celerity) and piston laws (Goring's solitary-wave law, sinusoid, a user's record)."""
from .motion import GoringSolitary, Sinusoid, TimeSeries, make_motion
from .solitary import SolitaryWave, exact_celerity, first_order, grimshaw_third_order

__all__ = ["SolitaryWave", "first_order", "grimshaw_third_order", "exact_celerity",
           "GoringSolitary", "Sinusoid", "TimeSeries", "make_motion"]
