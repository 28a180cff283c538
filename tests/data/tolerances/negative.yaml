max_age_ns: -5
