; W55: bank conflict, Intel's example [VT lipsbank_conflict.htm]. Stated: cycles 1, 2, 2, 3
; = 3 cycles (the mem / mem+32 pair stalls 1 cycle); reordered as `mov ecx, mem / add eax,
; 4 / mov edx, mem+32 / add ebx, 4`: cycles 1, 1, 2, 2 = 2 cycles. P5/PMMX, cached.
.586
.MODEL FLAT
.DATA
ALIGN 32
mem     DD      16 DUP(1)
.CODE
w55 PROC
        CLD
; PMMX-BEGIN conflict
mov ecx, mem
mov edx, mem+32
add eax, 4
add ebx ,4
; PMMX-END
        CLD
; PMMX-BEGIN reordered
mov ecx, mem
add eax, 4
mov edx, mem+32
add ebx ,4
; PMMX-END
        CLD
        RET
w55 ENDP
END w55
