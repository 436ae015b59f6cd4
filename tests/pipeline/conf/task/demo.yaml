x: 1.0        # m
a: 2.0        # 1/m
n: 50         # 1
mode: ok
sleep_s: 0.0  # s
