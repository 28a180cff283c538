identity_m: .nan
