import json,sys,random
a={json.loads(l)['episode_id']:json.loads(l) for l in open(sys.argv[1])}
b={json.loads(l)['episode_id']:json.loads(l) for l in open(sys.argv[2])}
ids=sorted(set(a)&set(b)); random.seed(0); n=len(ids)
for k in ['success','spl']:
    d=[a[i][k]-b[i][k] for i in ids]; m=sum(d)/n
    bs=sorted(sum(random.choice(d) for _ in range(n))/n for _ in range(10000))
    print(f"{k} diff over {n}: {m:+.3f} [{bs[249]:+.3f}, {bs[9749]:+.3f}]")
