import json,sys,random
eps=[json.loads(l) for l in open(sys.argv[1])]
random.seed(0)
n=len(eps)
for k in ['success','spl','ndtw','distance_to_goal','path_length','steps_taken']:
    v=[e[k] for e in eps]; m=sum(v)/n
    bs=sorted(sum(random.choice(v) for _ in range(n))/n for _ in range(10000))
    print(f"{k}: {m:.3f} [{bs[249]:.3f}, {bs[9749]:.3f}]")
