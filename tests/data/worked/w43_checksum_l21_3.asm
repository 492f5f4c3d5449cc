; W43: TCP/IP checksum, Listing 21.3, inner loop [GPBB ch.21]. Stated: 6 cycles per
; iteration (2 words per iteration). P5, buffer cached and aligned. ECX = iterations.
.586
.MODEL FLAT
.DATA
ALIGN 32
buffer  DW      512 DUP(1234h)
trips   DD      4
.CODE
w43 PROC
        MOV     ESI, OFFSET buffer
        MOV     ECX, [trips]
        SUB     EAX, EAX
        SUB     EBX, EBX
        SUB     EDX, EDX
        CLD
; PMMX-BEGIN l21_3
ckloop:
        mov     bh,[esi+3]         ;cycle 1 U-pipe
        add     esi,4              ;cycle 1 V-pipe
        shl     ebx,16             ;cycle 2 U-pipe
                                   ;cycle 2 V-pipe idle
                                   ; (register contention)
        or      ebx,edx            ;cycle 3 U-pipe
        mov     dl,[esi]           ;cycle 3 V-pipe
        add     eax,ebx            ;cycle 4 U-pipe
        mov     bl,[esi+2]         ;cycle 4 V-pipe
        adc     eax,0              ;cycle 5 U-pipe
        mov     dh,[esi+1]         ;cycle 5 V-pipe
        dec     ecx                ;cycle 6 U-pipe
        jnz     ckloop             ;cycle 6 V-pipe
; PMMX-END
        CLD
        RET
w43 ENDP
END w43
