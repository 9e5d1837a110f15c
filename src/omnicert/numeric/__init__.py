"""Numbers: decimal and rational text, exact and interval arithmetic, the SDP solves."""
