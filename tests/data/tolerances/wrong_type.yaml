max_age_ns: "soon"
