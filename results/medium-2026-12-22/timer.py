# Spearman between the stop step and the reference path length, per finished evaluation.
import gzip, json, math, glob, sys
def ref_len(p): return sum(math.dist(a,b) for a,b in zip(p,p[1:]))
import os
root=os.environ.get('REPRO', '/work/runs/medium/repro')
def ranks(x):
    o=sorted(range(len(x)),key=lambda i:x[i]); r=[0]*len(x); i=0
    while i<len(o):
        j=i
        while j+1<len(o) and x[o[j+1]]==x[o[i]]: j+=1
        for k in range(i,j+1): r[o[k]]=(i+j)/2
        i=j+1
    return r
def pearson(a,b):
    n=len(a); ma=sum(a)/n; mb=sum(b)/n
    sa=math.sqrt(sum((x-ma)**2 for x in a)); sb=math.sqrt(sum((y-mb)**2 for y in b))
    return sum((x-ma)*(y-mb) for x,y in zip(a,b))/(sa*sb) if sa and sb else float('nan')
for split in ['val_seen','val_unseen']:
    d=json.load(gzip.open(f'{root}/splits/{split}/{split}.json.gz','rt'))
    L={e['episode_id']:ref_len(e['reference_path']) for e in d['episodes']}
    for f in sorted(glob.glob(f'{root}/eval/**/seed_*/{split}/episodes.jsonl',recursive=True)):
        eps=[json.loads(l) for l in open(f)]
        st=[e for e in eps if e['actions'] and e['actions'][-1]==0]
        xs=[e['steps_taken'] for e in st]
        ys=[L[e['episode_id']] for e in st]
        print(split, f.split('/eval/')[1].rsplit('/',2)[0], 'stopped', len(xs), 'spearman', round(pearson(ranks(xs),ranks(ys)),3))
