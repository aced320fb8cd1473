description: ÿþ
