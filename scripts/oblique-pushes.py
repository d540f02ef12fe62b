#!/usr/bin/env python3
"""Both robustness engines on oblique and side-face pushes, which the benchmark fields (pushes along -n)
hardly contain: N seeded surface points of a scene, each pushed along -n tilted by up to 60 degrees (3 in 4
points) or along -n, both engines with 64-sided pyramids; prints, for all points, top faces and the other
faces, the finite/+inf agreement, the median |relative difference|, the counts above and below the LP by
more than 2 % and the worst of each, for the decoupled value and for min(slip, topple) (no rotational slip);
then the decoupled engine checked against the LP (--check flag: how many points it certifies and how many
unflagged points are above the LP by more than 2 %; --check lp: the same statistics with the LP's values at
the uncertified points) and each run's time.
  usage: scripts/oblique-pushes.py <scene> [points] [seed]      (from the source folder, after the build)"""
import json, math, random, subprocess, sys, tempfile, os
scene = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 300
seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
ply = os.path.join(tempfile.mkdtemp(), "cloud.ply")
subprocess.run(["./build/poise","--no-gui","cloud",scene,"--points",str(n),"--seed",str(seed),"--ascii","--out",ply],check=True,capture_output=True)
lines=open(ply).read().split("\n")
end=lines.index("end_header"); props=[l.split()[-1] for l in lines[:end] if l.startswith("property")]
pts=[]
for l in lines[end+1:]:
    if not l.strip(): continue
    v=dict(zip(props,map(float,l.split()))); pts.append(v)
rng=random.Random(seed); qs=[]
for v in pts:
    nrm=(v['nx'],v['ny'],v['nz']); e=[-c for c in nrm]
    # tilt -n by up to 60 degrees about a random axis perpendicular to n
    a=[rng.gauss(0,1) for _ in range(3)]; d=sum(x*y for x,y in zip(a,nrm)); a=[x-d*y for x,y in zip(a,nrm)]; na=math.sqrt(sum(x*x for x in a)); a=[x/na for x in a]
    t=math.radians(rng.uniform(0,60)) if rng.random()<0.75 else 0.0
    e=[math.cos(t)*x+math.sin(t)*y for x,y in zip(e,a)]
    qs.append([v['x'],v['y'],v['z']]+e+[abs(nrm[2])>0.9 and nrm[2]>0, t])
inp="\n".join(json.dumps(q[:6]) for q in qs)+"\n"
import time
seconds={}
def run(engine,*extra):
    t=time.time()
    r=subprocess.run(["./build/poise","--no-gui","robustness",scene,"--queries","-","--engine",engine,"--pyramid-sides","64",*extra],input=inp,capture_output=True,text=True)
    seconds[" ".join((engine,)+extra)]=time.time()-t
    return [json.loads(l) for l in r.stdout.split("\n") if l.strip()]
lp=run("lp"); de=run("decoupled"); flagged=run("decoupled","--check","flag"); fallback=run("decoupled","--check","lp")
def val(x): 
    v=x.get("robustness"); return math.inf if v=="inf" else v
rows=[]
for q,a,b,c,d in zip(qs,lp,de,flagged,fallback):
    if "error" in a or "error" in b: continue
    A=val(a); B=val(b); before=min(val({"robustness":b["slip"]}),val({"robustness":b["topple"]}))
    rows.append((q[6],A,B,before,b.get("mode"),val(c),c["certainty"],val(d)))
def stats(rows,idx):
    same=sum(1 for r in rows if math.isinf(r[1])==math.isinf(r[idx]))
    rel=sorted((r[idx]-r[1])/r[1] for r in rows if math.isfinite(r[1]) and math.isfinite(r[idx]) and r[1]>0)
    over2=sum(1 for x in rel if x>0.02); under2=sum(1 for x in rel if x<-0.02)
    med=sorted(abs(x) for x in rel)[len(rel)//2] if rel else 0
    return "finite/inf same %.1f%%, median |rel| %.2f%%, >+2%% %d, <-2%% %d, worst over %+.1f%%, worst under %+.1f%%"%(100*same/len(rows),100*med,over2,under2,100*max(rel),100*min(rel))
top=[r for r in rows if r[0]]; side=[r for r in rows if not r[0]]
for label,rs in (("all",rows),("top faces",top),("side/other faces",side)):
    print(scene,label,len(rs)); print("  without rotational slip:",stats(rs,3)); print("  decoupled:              ",stats(rs,2))
    certified=[r for r in rs if r[6]=="certified"]
    over=sum(1 for r in certified if math.isfinite(r[1]) and r[5]>r[1]*1.02)
    print("  --check flag:            %d of %d certified (%.1f%%), %d certified but > +2 %%"%(len(certified),len(rs),100*len(certified)/len(rs),over))
    print("  --check flag, its values:",stats(rs,5))
    print("  --check lp:              ",stats(rs,7))
print("seconds:",", ".join("%s %.1f"%kv for kv in seconds.items()))
