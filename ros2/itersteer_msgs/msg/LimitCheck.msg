# One of v, a, j against its limit.

# The true value (signed).
float64 value

# Its limit (a magnitude).
float64 limit

# |value| / limit.
float64 ratio

# |value| > limit.
bool violated
