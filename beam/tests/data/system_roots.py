# The roots of MPMATH_ROOTS in beam/tests/system_basis.rs: the free system's
# frequency equation of the thesis beam (the 4x4 boundary determinant in cos,
# sin, cosh, sinh, C = -A eliminated) at 60 digits with mpmath, its sign changes
# on a 0.01 grid refined by findroot. Run: python3 beam/tests/data/system_roots.py

from mpmath import mp, matrix, det, cos, sin, cosh, sinh, mpf, findroot
mp.dps=60
rho=mpf('0.27126'); L=mpf(5)
def roots(hub, tip, count=20):
    j=mpf(hub)/(rho*L**3); mu=mpf(tip)/(rho*L)
    def f(x):
        s,c,sh,ch=sin(x),cos(x),sinh(x),cosh(x)
        jl3=j*x**3; ml=mu*x
        M=matrix([[-2,jl3,jl3],[-(c+ch),-s,sh],[(s-sh)+ml*(c-ch),-c+ml*s,ch+ml*sh]])
        return det(M)/ch**2
    out=[]; x0=mpf('0.01'); f0=f(x0); x=x0
    while len(out)<count:
        x1=x+mpf('0.01'); f1=f(x1)
        if (f1>0)!=(f0>0):
            out.append(findroot(f,(x,x1),solver='anderson'))
        x,f0=x1,f1
    return out
for hub,tip in [(0.5,0.3),(0,0.3),(0.5,0)]:
    r=roots(hub,tip)
    print(hub,tip,[mp.nstr(v,20) for v in r])
